#include "graph/residue_search.hpp"

#include <algorithm>

#include <tbb/parallel_for.h>

namespace surfdiff {

ResidueAssignment nearest_residues_in_parts(const Structure& s, const std::vector<Vec3>& points, std::size_t parts) {
  parts = std::max<std::size_t>(1, std::min(parts, points.size()));
  if (parts == 1) return nearest_residues(s, points);
  std::vector<ResidueAssignment> part(parts);
  tbb::parallel_for(std::size_t(0), parts, [&](std::size_t p) {
    const auto first = points.begin() + std::ptrdiff_t(points.size() * p / parts);
    const auto last = points.begin() + std::ptrdiff_t(points.size() * (p + 1) / parts);
    part[p] = nearest_residues(s, std::vector<Vec3>(first, last));
  });
  ResidueAssignment all = std::move(part[0]);
  for (std::size_t p = 1; p < parts; ++p)
    all.point_residue.insert(all.point_residue.end(), part[p].point_residue.begin(), part[p].point_residue.end());
  return all;
}

}  // namespace surfdiff
