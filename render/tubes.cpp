#include "render/tubes.hpp"

#include <algorithm>
#include <cmath>

namespace surfdiff::render {

namespace {

constexpr float kPi = 3.14159265358979f;

// Uniform Catmull-Rom segment from p1 to p2 at t in [0, 1].
Vec3 catmull_rom(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3, float t) {
  const float t2 = t * t, t3 = t2 * t;
  return 0.5f * ((2.0f * p1) + (p2 - p0) * t + (2.0f * p0 - 5.0f * p1 + 4.0f * p2 - p3) * t2 +
                 (3.0f * p1 - p0 - 3.0f * p2 + p3) * t3);
}

std::vector<Vec3> spline(const std::vector<Vec3>& ca, int samples) {
  std::vector<Vec3> out;
  const int n = int(ca.size());
  auto at = [&](int i) { return ca[std::size_t(std::clamp(i, 0, n - 1))]; };
  for (int i = 0; i + 1 < n; ++i)
    for (int k = 0; k < samples; ++k)
      out.push_back(catmull_rom(at(i - 1), at(i), at(i + 1), at(i + 2), float(k) / float(samples)));
  out.push_back(ca.back());
  return out;
}

Vec3 any_perpendicular(const Vec3& t) {
  const Vec3 a = std::fabs(t.x) < 0.9f ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return normalized(cross(t, a));
}

void add_tube(Mesh& m, const std::vector<Vec3>& path, const TubeOptions& o) {
  const std::size_t n = path.size(), sides = std::size_t(std::max(3, o.sides));
  std::vector<Vec3> tangent(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = path[std::min(i + 1, n - 1)] - path[i > 0 ? i - 1 : 0];
    tangent[i] = normalized(d);
    if (norm(tangent[i]) == 0) tangent[i] = i > 0 ? tangent[i - 1] : Vec3{0, 0, 1};
  }
  const auto base = std::uint32_t(m.positions.size());
  Vec3 normal = any_perpendicular(tangent[0]);
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {  // parallel transport: remove the component along the new tangent
      normal = normalized(normal - tangent[i] * dot(normal, tangent[i]));
      if (norm(normal) == 0) normal = any_perpendicular(tangent[i]);
    }
    const Vec3 binormal = cross(tangent[i], normal);
    for (std::size_t k = 0; k < sides; ++k) {
      const float a = 2 * kPi * float(k) / float(sides);
      const Vec3 d = normal * std::cos(a) + binormal * std::sin(a);
      m.positions.push_back(path[i] + d * o.radius);
      m.normals.push_back(d);
    }
  }
  auto ring = [&](std::size_t i, std::size_t k) { return base + std::uint32_t(i * sides + k % sides); };
  for (std::size_t i = 0; i + 1 < n; ++i)
    for (std::size_t k = 0; k < sides; ++k) {
      m.triangles.push_back({ring(i, k), ring(i, k + 1), ring(i + 1, k)});
      m.triangles.push_back({ring(i, k + 1), ring(i + 1, k + 1), ring(i + 1, k)});
    }
  // End caps: a fan around a centre vertex facing out of each end.
  for (int end = 0; end < 2; ++end) {
    const std::size_t i = end == 0 ? 0 : n - 1;
    const Vec3 out = end == 0 ? -tangent[0] : tangent[n - 1];
    const auto first = std::uint32_t(m.positions.size());
    m.positions.push_back(path[i]);
    m.normals.push_back(out);
    for (std::size_t k = 0; k < sides; ++k) {
      m.positions.push_back(m.positions[ring(i, k)]);
      m.normals.push_back(out);
    }
    for (std::size_t k = 0; k < sides; ++k) {
      const auto a = first + 1 + std::uint32_t(k), b = first + 1 + std::uint32_t((k + 1) % sides);
      if (end == 0)
        m.triangles.push_back({first, b, a});
      else
        m.triangles.push_back({first, a, b});
    }
  }
}

}  // namespace

std::vector<std::vector<Vec3>> ca_traces(const Structure& s, const TubeOptions& options) {
  std::vector<std::vector<Vec3>> traces;
  const Atom* previous = nullptr;
  for (const Atom& a : s.atoms) {
    if (a.name != "CA" || a.element != "C") continue;
    const bool joins = previous && previous->chain == a.chain &&
                       norm(a.position - previous->position) <= options.max_ca_gap;
    if (!joins) traces.emplace_back();
    traces.back().push_back(a.position);
    previous = &a;
  }
  return traces;
}

Mesh backbone_tubes(const Structure& s, const TubeOptions& options) {
  Mesh m;
  for (const std::vector<Vec3>& trace : ca_traces(s, options))
    if (trace.size() >= 2) add_tube(m, spline(trace, std::max(1, options.samples_per_residue)), options);
  return m;
}

}  // namespace surfdiff::render
