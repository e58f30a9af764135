// Unmapped triangles (SPEC.md §8): those whose vertices or centroid leave the target's active cells.
#pragma once

#include <cstdint>
#include <vector>

#include "nodes/lattice.hpp"
#include "nodes/mesh.hpp"

namespace surfdiff {

struct UnmappedOptions {
  // A point counts as inside an active cell when a cell within tolerance·Δ of it (per axis) is
  // active: mapped vertices stop within the mapping's freeze bound of the iso-surface, which
  // may be just across a cell face from the cell the surface crosses.
  float tolerance = 0.05f;
};

// True when p lies in (or within tolerance of) a cell of `lattice` marked in `active`.
bool in_active_cell(const Vec3& p, const Lattice& lattice, const std::vector<std::uint8_t>& active,
                    float tolerance);

// Per triangle of the mapped mesh: 1 = unmapped (a vertex or the centroid is not in a cell
// crossed by the target iso-surface), 0 = mapped. `target_active` is on `lattice`.
std::vector<std::uint8_t> unmapped_triangles(const Mesh& mapped, const Lattice& lattice,
                                             const std::vector<std::uint8_t>& target_active,
                                             const UnmappedOptions& o = {});

}  // namespace surfdiff
