#include "graph/point_parts.hpp"

#include <algorithm>
#include <atomic>

#include <tbb/parallel_for.h>

namespace surfdiff {

namespace {

// Part p of n parts of `count` items: [first, last).
std::pair<std::size_t, std::size_t> part_range(std::size_t count, std::size_t p, std::size_t n) {
  return {count * p / n, count * (p + 1) / n};
}

}  // namespace

ResidueAssignment nearest_residues_in_parts(const Structure& s, const std::vector<Vec3>& points, std::size_t parts) {
  parts = std::max<std::size_t>(1, std::min(parts, points.size()));
  if (parts == 1) return nearest_residues(s, points);
  std::vector<ResidueAssignment> part(parts);
  tbb::parallel_for(std::size_t(0), parts, [&](std::size_t p) {
    const auto [first, last] = part_range(points.size(), p, parts);
    part[p] = nearest_residues(s, std::vector<Vec3>(points.begin() + std::ptrdiff_t(first),
                                                    points.begin() + std::ptrdiff_t(last)));
  });
  ResidueAssignment all = std::move(part[0]);
  for (std::size_t p = 1; p < parts; ++p)
    all.point_residue.insert(all.point_residue.end(), part[p].point_residue.begin(), part[p].point_residue.end());
  return all;
}

void AttributeInParts::sample(const std::vector<Vec3>& points, std::vector<float>& out) const {
  const std::size_t parts = std::max<std::size_t>(1, std::min(parts_, points.size() / std::max<std::size_t>(1, min_points_)));
  if (parts == 1) return inner_.sample(points, out);
  out.assign(points.size(), 0.0f);
  std::atomic<bool> miscounted{false};
  tbb::parallel_for(std::size_t(0), parts, [&](std::size_t p) {
    const auto [first, last] = part_range(points.size(), p, parts);
    std::vector<float> values;
    inner_.sample(std::vector<Vec3>(points.begin() + std::ptrdiff_t(first), points.begin() + std::ptrdiff_t(last)),
                  values);
    if (values.size() == last - first)
      std::copy(values.begin(), values.end(), out.begin() + std::ptrdiff_t(first));
    else
      miscounted = true;
  });
  if (miscounted) out.clear();  // as the inner attribute answered: the wrong number of values (sample_all says so)
}

}  // namespace surfdiff
