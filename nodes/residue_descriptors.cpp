#include "nodes/residue_descriptors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace surfdiff {

namespace {

// Area-weighted mean and maximum of values per residue, over vertices of positive weight.
void gather(const std::vector<float>& values, const std::vector<double>& w, const std::vector<int>& residue_of,
            std::vector<ResidueDescriptors>& out, double ResidueDescriptors::*mean, double ResidueDescriptors::*max) {
  if (values.empty()) return;
  std::vector<double> sum(out.size(), 0.0);
  for (std::size_t v = 0; v < values.size(); ++v) {
    if (!(w[v] > 0)) continue;
    ResidueDescriptors& r = out[std::size_t(residue_of[v])];
    sum[std::size_t(residue_of[v])] += w[v] * values[v];
    r.*max = std::isnan(r.*max) ? double(values[v]) : std::max(r.*max, double(values[v]));
  }
  for (std::size_t k = 0; k < out.size(); ++k)
    if (out[k].area > 0) out[k].*mean = sum[k] / out[k].area;
}

}  // namespace

std::vector<ResidueDescriptors> residue_descriptors(const Structure& s, const Mesh& surface,
                                                    const std::vector<std::uint8_t>& unmapped,
                                                    const LocalDescriptors& local) {
  return residue_descriptors(nearest_residues(s, surface.positions), surface, unmapped, local);
}

std::vector<ResidueDescriptors> residue_descriptors(const ResidueAssignment& a, const Mesh& surface,
                                                    const std::vector<std::uint8_t>& unmapped,
                                                    const LocalDescriptors& local) {
  if (a.point_residue.size() != surface.positions.size())
    throw std::invalid_argument("residue_descriptors: the assignment is not of this surface's vertices");
  const std::vector<double> w = mapped_vertex_weights(surface, unmapped);
  std::vector<ResidueDescriptors> out(a.residues.size());
  for (std::size_t k = 0; k < out.size(); ++k) out[k].id = a.residues[k];
  for (std::size_t v = 0; v < w.size(); ++v)
    if (w[v] > 0) {
      ResidueDescriptors& r = out[std::size_t(a.point_residue[v])];
      r.area += w[v];
      ++r.vertices;
    }
  gather(local.d_phi, w, a.point_residue, out, &ResidueDescriptors::d_phi_mean, &ResidueDescriptors::d_phi_max);
  gather(local.d_sign, w, a.point_residue, out, &ResidueDescriptors::d_sign_mean, &ResidueDescriptors::d_sign_max);
  gather(local.g, w, a.point_residue, out, &ResidueDescriptors::g_mean, &ResidueDescriptors::g_max);
  return out;
}

}  // namespace surfdiff
