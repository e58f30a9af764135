// Local and global difference descriptors of a mapped pair (SPEC.md §10, paper Eq. 7–9).
#pragma once

#include <cstdint>
#include <vector>

#include "nodes/mesh.hpp"

namespace surfdiff {

// Per vertex of the mapped mesh.
struct LocalDescriptors {
  std::vector<float> phi_source;  // φ_S at the vertex's source position (S's own frame)
  std::vector<float> phi_target;  // φ_T at its mapped position
  std::vector<float> d_phi;       // |φ_S − φ_T| (Eq. 7)
  std::vector<float> d_sign;      // 1 where the signs differ, else 0 (Eq. 8)
  std::vector<float> g;           // path length, Å
};

// d_phi and d_sign from sampled potentials (phi vectors may be empty: no attribute).
LocalDescriptors local_descriptors(std::vector<float> phi_source, std::vector<float> phi_target,
                                   std::vector<float> g);

struct GlobalDescriptors {
  // Area-weighted means (Eq. 9): triangle value = mean of its vertices, area of the mapped
  // (target-side) triangle; over mapped triangles only, and over all triangles.
  double D_phi = 0, D_sign = 0, G = 0;
  double D_phi_all = 0, D_sign_all = 0, G_all = 0;
  double mapped_area = 0, unmapped_area = 0, total_area = 0;  // Å²
  double unmapped_fraction = 0;
  std::size_t triangles = 0, unmapped_triangles = 0;
  bool has_attribute = false;
};

GlobalDescriptors global_descriptors(const Mesh& mapped, const LocalDescriptors& local,
                                     const std::vector<std::uint8_t>& unmapped);

}  // namespace surfdiff
