// Adaptive refinement of the mapped mesh (SPEC.md §8): split triangles with edges longer than Δ.
#pragma once

#include <cstdint>
#include <vector>

#include "nodes/mesh.hpp"

namespace surfdiff {

struct RefinementOptions {
  int max_level = 2;          // subdivision rounds at most (0 = off)
  float max_edge = 1.0f;      // × Δ: edges of the mapped mesh longer than this are split
};

// One subdivision round. Triangles with 3, 2, 1 flagged edges become 4, 3, 2 triangles, keeping
// their orientation; unflagged triangles are kept. New vertices are appended after the old
// ones; edge_parents[i] holds the two old vertices whose edge new vertex (old_count + i) splits.
struct Subdivision {
  std::vector<Triangle> triangles;
  std::vector<std::array<std::uint32_t, 2>> edge_parents;
  std::size_t split_triangles = 0;
};

// Flags every edge of `triangles` whose length in `positions` exceeds max_edge_length.
Subdivision subdivide(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                      float max_edge_length);

}  // namespace surfdiff
