#include "nodes/refinement.hpp"

#include <unordered_map>

namespace surfdiff {

Subdivision subdivide(const std::vector<Vec3>& positions, const std::vector<Triangle>& triangles,
                      float max_edge_length) {
  Subdivision out;
  const std::uint32_t old_count = std::uint32_t(positions.size());
  const float limit2 = max_edge_length * max_edge_length;
  std::unordered_map<std::uint64_t, std::uint32_t> midpoint;  // edge key → new vertex
  auto key = [](std::uint32_t a, std::uint32_t b) {
    return a < b ? (std::uint64_t(a) << 32 | b) : (std::uint64_t(b) << 32 | a);
  };
  auto flagged = [&](std::uint32_t a, std::uint32_t b) {
    const Vec3 d = positions[a] - positions[b];
    return dot(d, d) > limit2;
  };
  // Midpoints are numbered in the order triangles meet their edges: deterministic.
  auto mid = [&](std::uint32_t a, std::uint32_t b) {
    auto [it, fresh] = midpoint.emplace(key(a, b), old_count + std::uint32_t(out.edge_parents.size()));
    if (fresh) out.edge_parents.push_back({std::min(a, b), std::max(a, b)});
    return it->second;
  };
  out.triangles.reserve(triangles.size() * 2);
  for (const Triangle& t : triangles) {
    const bool f[3] = {flagged(t[0], t[1]), flagged(t[1], t[2]), flagged(t[2], t[0])};
    const int count = int(f[0]) + int(f[1]) + int(f[2]);
    if (count == 0) {
      out.triangles.push_back(t);
      continue;
    }
    ++out.split_triangles;
    if (count == 3) {
      const std::uint32_t m01 = mid(t[0], t[1]), m12 = mid(t[1], t[2]), m20 = mid(t[2], t[0]);
      out.triangles.push_back({t[0], m01, m20});
      out.triangles.push_back({m01, t[1], m12});
      out.triangles.push_back({m20, m12, t[2]});
      out.triangles.push_back({m01, m12, m20});
    } else if (count == 2) {
      // Rotate so the unflagged edge is (c, a): flagged a–b and b–c.
      int r = 0;
      while (f[(r + 2) % 3]) ++r;  // edge r+2 = (t[r+2], t[r]) is the unflagged one
      const std::uint32_t a = t[r], b = t[(r + 1) % 3], c = t[(r + 2) % 3];
      const std::uint32_t mab = mid(a, b), mbc = mid(b, c);
      out.triangles.push_back({mab, b, mbc});
      // The remaining quad a, mab, mbc, c, cut along its shorter diagonal.
      const Vec3 pa = positions[a], pc = positions[c];
      const Vec3 pmab = (positions[a] + positions[b]) * 0.5f, pmbc = (positions[b] + positions[c]) * 0.5f;
      const Vec3 d1 = pa - pmbc, d2 = pmab - pc;
      if (dot(d1, d1) <= dot(d2, d2)) {
        out.triangles.push_back({a, mab, mbc});
        out.triangles.push_back({a, mbc, c});
      } else {
        out.triangles.push_back({a, mab, c});
        out.triangles.push_back({mab, mbc, c});
      }
    } else {
      int r = 0;
      while (!f[r]) ++r;  // edge r = (t[r], t[r+1]) is the flagged one
      const std::uint32_t a = t[r], b = t[(r + 1) % 3], c = t[(r + 2) % 3];
      const std::uint32_t m = mid(a, b);
      out.triangles.push_back({a, m, c});
      out.triangles.push_back({m, b, c});
    }
  }
  return out;
}

}  // namespace surfdiff
