// A molecular surface: the mesh extracted from a density, with the lattice and active cells.
#pragma once

#include <cstdint>
#include <vector>

#include "nodes/lattice.hpp"
#include "nodes/mesh.hpp"

namespace surfdiff {

struct Surface {
  Mesh mesh;
  Lattice lattice;  // the lattice the density lived on
  float iso = 0.5f;
  // Per node index of `lattice`: 1 when the cell whose lowest corner is that node is active
  // (its 8 corners are not all on one side of iso), else 0. Cells on the upper faces are 0.
  std::vector<std::uint8_t> active;
};

// The active-cell mask of a density at iso, as stored in Surface::active.
std::vector<std::uint8_t> active_cells(const ScalarField& density, float iso);

}  // namespace surfdiff
