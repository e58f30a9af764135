// The common lattice of a pair: the target's density copied, the source's resampled after alignment.
#pragma once

#include <cstdint>
#include <vector>

#include "nodes/alignment.hpp"
#include "nodes/gaussian_density.hpp"
#include "nodes/lattice.hpp"
#include "nodes/surface.hpp"

namespace surfdiff {

// The aligned lattice (target frame) that covers the target's lattice and the source's atoms
// moved by source_to_target, padded as DensityOptions says.
Lattice pair_lattice(const Lattice& target_lattice, const std::vector<DensityAtom>& source_atoms,
                     const RigidTransform& source_to_target, const DensityOptions& o);

// `field` on `dest`, a lattice of the same spacing whose nodes coincide with field's (both on
// spacing·ℤ³): values copied, zero where field has no node.
ScalarField embed(const ScalarField& field, const Lattice& dest);

// active_cells(embedded, iso), where embedded = embed(field, embedded.lattice), from `active`,
// field's own mask at active_iso (Surface::active of field's marching tetrahedra): copied into
// place when every node on field's faces is below iso (what DensityOptions' padding ensures), so
// that no cell reaching beyond field's box can be active; computed on `embedded` otherwise.
std::vector<std::uint8_t> embed_active_cells(const ScalarField& field, const std::vector<std::uint8_t>& active,
                                             float active_iso, const ScalarField& embedded, float iso);

// `field` (in its own frame) seen in the frame that `to_dest` maps it to: each node x of
// `dest` gets field(to_dest⁻¹(x)) by trilinear interpolation, zero outside field's box.
ScalarField resample(const ScalarField& field, const RigidTransform& to_dest, const Lattice& dest);
// resample's planes k_begin … k_end − 1 of out (out.values sized to out.lattice, the dest), so
// that a caller may fill the planes on several threads; every node is computed alone, so the
// values do not depend on how the planes are split.
void resample_planes(const ScalarField& field, const RigidTransform& to_dest, ScalarField& out, int k_begin,
                     int k_end);

}  // namespace surfdiff
