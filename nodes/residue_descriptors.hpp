// The local descriptors gathered per residue: where on the molecule the differences lie.
#pragma once

#include <cstdint>
#include <vector>

#include "nodes/descriptors.hpp"
#include "nodes/mesh.hpp"
#include "nodes/nearest_residue.hpp"

namespace surfdiff {

// One residue's share of the mapped surface. Means are area-weighted with the vertex weights of
// mapped_vertex_weights() (as D_phi and G are); maxima run over the same vertices (weight > 0).
struct ResidueDescriptors {
  ResidueId id;
  double area = 0;           // Å², the mapped surface nearest to this residue
  std::size_t vertices = 0;  // vertices of mapped triangles nearest to it
  double d_phi_mean = GlobalDescriptors::nan, d_phi_max = GlobalDescriptors::nan;    // kT/e
  double d_sign_mean = GlobalDescriptors::nan, d_sign_max = GlobalDescriptors::nan;
  double g_mean = GlobalDescriptors::nan, g_max = GlobalDescriptors::nan;            // Å
};

// One entry per residue of s, in file order (area 0 and NaN statistics for a residue no mapped
// vertex is nearest to). surface: the mapped mesh with its positions in s's frame (the mapped
// positions for the target, the backtracked source positions for the source); unmapped per
// triangle; local: the pair's per-vertex descriptors (d_phi, d_sign may be empty).
std::vector<ResidueDescriptors> residue_descriptors(const Structure& s, const Mesh& surface,
                                                    const std::vector<std::uint8_t>& unmapped,
                                                    const LocalDescriptors& local);
// The same with each vertex's residue given (a.point_residue, one per surface vertex).
std::vector<ResidueDescriptors> residue_descriptors(const ResidueAssignment& a, const Mesh& surface,
                                                    const std::vector<std::uint8_t>& unmapped,
                                                    const LocalDescriptors& local);

}  // namespace surfdiff
