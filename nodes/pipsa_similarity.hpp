// PIPSA's electrostatic similarity on a lattice (Blomberg et al. 1999, webPIPSA: Richter et
// al. 2008, Nucleic Acids Res. 36:W276): the Hodgkin index of two potentials over the lattice
// nodes that lie in both molecules' skins, so a pair's SI_pipsa can be set beside webPIPSA's.
#pragma once

#include <cstdint>
#include <vector>

#include "nodes/alignment.hpp"
#include "nodes/attribute_sampling.hpp"
#include "nodes/lattice.hpp"
#include "nodes/structure.hpp"

namespace surfdiff {

// PIPSA's defaults: the skin begins at the probe-accessible surface of a 3 Å probe (atom
// radius + 3 Å) and is 4 Å thick (out to atom radius + 7 Å).
struct PipsaOptions {
  float probe_radius = 3.0f;    // Å
  float skin_thickness = 4.0f;  // Å
};

// Spheres (centre, radius) of the heavy atoms of s, moved by `to_frame`.
struct SkinAtoms {
  std::vector<Vec3> centres;
  std::vector<float> radii;
};
SkinAtoms skin_atoms(const Structure& s, const RigidTransform& to_frame);

// The lattice of this spacing (on spacing·ℤ³) that holds the molecule's skin.
Lattice skin_lattice(const SkinAtoms& atoms, float spacing, const PipsaOptions& o);

// A lattice node's position as spacing·(global index) (origin = spacing·first index): the same
// float value on every lattice of one spacing, so that a skin computed on one molecule's own
// lattice holds for the nodes another lattice shares with it.
Vec3 skin_node(const Lattice& lattice, int i, int j, int k);

// 1 at every node x with probe ≤ min_i(|x − c_i| − r_i) ≤ probe + skin: outside every atom's
// probe-accessible sphere and inside some atom's outer skin sphere (x = skin_node(...)).
std::vector<std::uint8_t> skin_mask(const SkinAtoms& atoms, const Lattice& lattice, const PipsaOptions& o);
// The same mask on the nodes where `within` (one value per node) is non-zero, and 0 elsewhere:
// what a pair needs of its source's skin, inside its target's; the nodes outside are not visited.
std::vector<std::uint8_t> skin_mask(const SkinAtoms& atoms, const Lattice& lattice, const PipsaOptions& o,
                                    const std::vector<std::uint8_t>& within);

// One molecule's skin on its own skin_lattice, in its own frame: what a pair needs of its target
// (a member keeps it, MemberProducts::pipsa_skin), so that a pair computes only its source's.
struct MoleculeSkin {
  Lattice lattice;
  std::vector<std::uint8_t> mask;
};
MoleculeSkin molecule_skin(const Structure& s, float spacing, const PipsaOptions& o = {});

struct PipsaSimilarity {
  double SI = 0, ED = 0;      // Hodgkin index 2·Σ φ_S·φ_T / Σ (φ_S² + φ_T²), distance sqrt(2 − 2·SI)
  std::size_t points = 0;     // nodes summed over (in both skins, inside both maps)
  std::size_t outside = 0;    // nodes of both skins dropped because a map does not reach them
};

// The source S is moved into T's frame by source_to_target; phi_S is sampled in S's own frame.
// The region is the nodes of T's skin lattice in both skins (all that both skins share), at the
// lattice spacing of T_skin, which must have been made with the same options o. SI is NaN when
// no node is in both skins or both potentials vanish there.
PipsaSimilarity pipsa_similarity(const Structure& S, const ScalarAttribute& phi_S, const MoleculeSkin& T_skin,
                                 const ScalarAttribute& phi_T, const RigidTransform& source_to_target,
                                 const PipsaOptions& o = {});
// The same with T's skin computed here.
PipsaSimilarity pipsa_similarity(const Structure& S, const ScalarAttribute& phi_S, const Structure& T,
                                 const ScalarAttribute& phi_T, const RigidTransform& source_to_target,
                                 float spacing, const PipsaOptions& o = {});

}  // namespace surfdiff
