// An indexed triangle mesh (welded vertices, outward normals) and its topological checks.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "nodes/vec3.hpp"

namespace surfdiff {

using Triangle = std::array<std::uint32_t, 3>;  // counter-clockwise seen from outside

struct Mesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  // unit, outward (away from atoms); may be empty
  std::vector<Triangle> triangles;

  std::size_t vertex_count() const { return positions.size(); }
};

double triangle_area(const Mesh& m, const Triangle& t);
double surface_area(const Mesh& m);
// Area-weighted vertex normals from the triangles' orientation.
std::vector<Vec3> vertex_normals(const Mesh& m);

struct MeshTopology {
  std::size_t vertices = 0, edges = 0, triangles = 0;
  std::size_t boundary_edges = 0;      // edges in exactly one triangle
  std::size_t nonmanifold_edges = 0;   // edges in three or more triangles
  std::size_t misoriented_edges = 0;   // edges whose two triangles traverse it the same way
  std::size_t duplicate_vertices = 0;  // vertices at exactly the position of an earlier one
  std::size_t unused_vertices = 0;
  int components = 0;                  // connected components (by shared edges)
  std::vector<int> euler_per_component;  // V − E + F of each component
  // Closed, oriented 2-manifold with no duplicates and every component's χ even and ≤ 2.
  bool closed_manifold() const;
  int euler() const;   // V − E + F of the whole mesh
  int genus() const;   // Σ (2 − χ_c)/2 over components (handles)
};

MeshTopology mesh_topology(const Mesh& m);

// Minimum interior angle of each triangle, degrees.
std::vector<float> min_angles(const Mesh& m);

}  // namespace surfdiff
