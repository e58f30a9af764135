// Surface extraction by marching tetrahedra (SPEC.md §4): welded, outward-oriented, with active cells.
#pragma once

#include "nodes/lattice.hpp"
#include "nodes/surface.hpp"

namespace surfdiff {

struct MarchingTetrahedraOptions {
  float iso = 0.5f;
  // Vertex normals from the density gradient; off for a caller that moves the vertices and
  // makes its own (regularisation does: finish_regularisation), which saves a gradient sample per
  // vertex (about 3 ms of a CALB member at 1 Å). Off, mesh.normals is empty.
  bool normals = true;
};

// Extracts the iso-surface of `density` (inside where ρ ≥ iso). Every lattice edge holds at
// most one vertex, shared by all triangles using it; triangles are counter-clockwise seen from
// outside (lower density); normals are −∇ρ/|∇ρ|. The density must be below iso on the lattice
// boundary for the surface to be closed (the padding of DensityOptions ensures it).
Surface marching_tetrahedra(const ScalarField& density, const MarchingTetrahedraOptions& o = {});

}  // namespace surfdiff
