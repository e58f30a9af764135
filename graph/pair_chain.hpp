// The pair comparison as one chain of nodes: per-member products, then source → target mapping.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nodes/alignment.hpp"
#include "nodes/apbs_runner.hpp"
#include "nodes/attribute_sampling.hpp"
#include "nodes/coulomb_potential.hpp"
#include "nodes/descriptors.hpp"
#include "nodes/gaussian_density.hpp"
#include "nodes/mapping.hpp"
#include "nodes/pdb2pqr_changes.hpp"
#include "nodes/pipsa_similarity.hpp"
#include "nodes/refinement.hpp"
#include "nodes/regularisation.hpp"
#include "nodes/residue_descriptors.hpp"
#include "nodes/structure.hpp"
#include "nodes/surface.hpp"
#include "nodes/two_way_gvf.hpp"
#include "nodes/unmapped_triangles.hpp"

namespace surfdiff {
namespace ocl {
class Context;
}

// Where each member's electrostatic potential φ (kT/e) comes from.
struct PotentialOptions {
  enum class Kind { Auto, None, Dx, Coulomb, Apbs };
  Kind kind = Kind::Auto;  // Auto: Coulomb for members with charges (PQR), else none
  std::string dx_source, dx_target;  // Kind::Dx: one APBS map per member of the pair
  ApbsOptions apbs;
  CoulombOptions coulomb;
  // φ is sampled this far (Å) outside the surface, along its outward normal (--potential-offset;
  // 0 samples on the surface, as the paper does).
  float offset = 0.0f;
  // Vertices that read |φ| above this (kT/e) are counted, and the pair warns (a sample next to
  // a charge: the surface and the potential from different atoms, or a dx: map of other atoms).
  float outlier_bound = 50.0f;
};
// "auto", "none", "coulomb", "apbs" or "dx:SOURCE.dx,TARGET.dx"; InputError("--potential").
PotentialOptions parse_potential(const std::string& spec);
const char* to_string(PotentialOptions::Kind k);

struct PairOptions {
  StructureOptions structure;
  DensityOptions density;
  RegularisationOptions regularisation;
  AlignmentOptions alignment;
  GvfOptions gvf;
  MappingOptions mapping;
  RefinementOptions refinement;
  UnmappedOptions unmapped;
  PotentialOptions potential;
  bool align = true;  // false: use the structures as they are (pre-aligned frames, synthetic shapes)
  bool residues = true;  // fill PairResult's residue descriptors (an output choice, not a parameter)
  // A member keeps its PIPSA skin (MemberProducts::pipsa_skin) for the pairs it is the target of;
  // the pair command's source is no pair's target (an economy, not a parameter).
  bool pipsa_skin = true;
  void validate() const;  // every step's options; InputError naming the option
};

// What a member contributes to every pair it is in: computed once, shared read-only.
struct MemberProducts {
  Structure structure;  // as read from the input: its backbone aligns the pair
  // The atoms the surface and the potential are computed from: the input's own, or, with
  // --potential apbs on a PDB/mmCIF input, the atoms of pdb2pqr's PQR (rebuilt side chains,
  // hydrogens; ligands it drops are absent), so that no charge lies outside the surface.
  Structure surface_structure;
  bool from_pdb2pqr = false;
  Pdb2pqrChanges pdb2pqr;  // when from_pdb2pqr
  std::vector<DensityAtom> atoms;
  Density density;      // own frame, own lattice
  // density_bound(density): bounds the pair lattice's copy of it and its resampling (each
  // value a convex combination of these, within rounding) for the mapping (MappingOptions).
  float density_max = std::numeric_limits<float>::infinity();
  Surface surface;      // regularised mesh, own frame
  std::shared_ptr<const ScalarAttribute> potential;  // null: no attribute
  // PIPSA's skin of surface_structure at the density spacing, for the pairs this member is the
  // target of (null without a potential).
  std::shared_ptr<const MoleculeSkin> pipsa_skin;
  // The residue nearest to each vertex of surface.mesh (of surface_structure), when the pairs
  // report residues (PairOptions::residues): a pair searches only the vertices it added.
  std::shared_ptr<const ResidueAssignment> surface_residues;
  RegularisationReport regularisation;
  double t_vol = 0, t_mesh = 0, t_potential = 0;     // ms
};

// dx_path: the member's map when options.potential.kind is Dx. The member chain's steps
// (graph/member_chain.hpp) in a row, waiting for ctx's device (serial C++ without ctx).
MemberProducts prepare_member(const Structure& s, const PairOptions& o, const std::string& dx_path,
                              const ocl::Context* ctx);

struct PairTimes {  // ms, as the paper's Table 1 (SPEC.md §12)
  double t_vol = 0, t_mesh = 0, t_gvf = 0, t_map = 0, t_sub = 0, t_back = 0, t_meas = 0;
  double sum() const { return t_vol + t_mesh + t_gvf + t_map + t_sub + t_back + t_meas; }
  // One-time device set-up paid before the pair (OpenCL context, every program built or loaded
  // from the program cache; ocl::Context::warm_programs): not in sum(), 0 when not measured.
  double t_setup = 0;
};

struct PairResult {
  std::string source_label, target_label, source_path, target_path;
  Alignment alignment;
  Lattice lattice;                 // the pair lattice (target frame)
  Mesh mapped;                     // mapped positions (target frame), refined triangles
  std::vector<Vec3> source_positions;  // each vertex's position on S, in S's own frame
  std::vector<std::uint8_t> unmapped;  // per triangle
  std::vector<std::uint8_t> converged; // per vertex: its path (mapping / transport) froze
  LocalDescriptors local;
  GlobalDescriptors global;
  // Per residue of T (over the mapped positions) and of S (over the backtracked source
  // positions), and T's structure for the annotated PDB.
  std::vector<ResidueDescriptors> target_residues, source_residues;
  Structure target_structure;
  std::size_t source_vertices = 0;     // #V before refinement
  int gvf_iterations = 0;
  float gvf_residual = 0;
  std::size_t border_source = 0, border_target = 0, border_both = 0;
  int map_iterations = 0;
  std::size_t map_unconverged = 0;
  int refinement_levels = 0;
  std::size_t refined_vertices = 0, backtrack_unconverged = 0;
  PotentialOutliers outliers;     // |φ| above PotentialOptions::outlier_bound (when a potential)
  std::string worst_atom;         // the atom nearest to the worst vertex's sample, e.g. "4o4w A:GLU25 OE1 0.24 A"
  std::optional<Pdb2pqrChanges> source_pdb2pqr, target_pdb2pqr;  // members whose atoms came from pdb2pqr
  PairTimes times;
};

// Maps S onto T and measures the differences (SPEC.md §2, §6–§10). Member products' t_vol and
// t_mesh are added to the pair's when include_member_times (a cold pair, as in the paper).
PairResult compare_pair(const MemberProducts& source, const MemberProducts& target,
                        const PairOptions& o, const ocl::Context* ctx,
                        bool include_member_times = true);

// One line when vertices sampled |φ| above the bound ("" otherwise): how many, the worst value
// and the atom nearest to its sample.
std::string potential_warning(const PairResult& r);

}  // namespace surfdiff
