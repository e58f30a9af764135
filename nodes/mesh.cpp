#include "nodes/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>
#include <unordered_map>

namespace surfdiff {

double triangle_area(const Mesh& m, const Triangle& t) {
  const Vec3& a = m.positions[t[0]];
  return 0.5 * double(norm(cross(m.positions[t[1]] - a, m.positions[t[2]] - a)));
}

double surface_area(const Mesh& m) {
  double sum = 0;
  for (const Triangle& t : m.triangles) sum += triangle_area(m, t);
  return sum;
}

std::vector<Vec3> vertex_normals(const Mesh& m) {
  std::vector<Vec3> n(m.positions.size());
  for (const Triangle& t : m.triangles) {
    const Vec3& a = m.positions[t[0]];
    const Vec3 face = cross(m.positions[t[1]] - a, m.positions[t[2]] - a);  // |face| = 2·area
    for (std::uint32_t v : t) n[v] += face;
  }
  for (Vec3& v : n) v = normalized(v);
  return n;
}

bool MeshTopology::closed_manifold() const {
  if (boundary_edges || nonmanifold_edges || misoriented_edges || duplicate_vertices) return false;
  for (int chi : euler_per_component)
    if (chi > 2 || chi % 2 != 0) return false;
  return components > 0;
}

int MeshTopology::euler() const { return int(vertices) - int(edges) + int(triangles); }

int MeshTopology::genus() const {
  int g = 0;
  for (int chi : euler_per_component) g += (2 - chi) / 2;
  return g;
}

namespace {

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); }
};

}  // namespace

MeshTopology mesh_topology(const Mesh& m) {
  MeshTopology t;
  t.vertices = m.positions.size();
  t.triangles = m.triangles.size();
  // Per undirected edge: how many triangles use it, and the sum of directions (+1 for a→b with
  // a < b, −1 for b→a): a consistently oriented pair cancels to 0.
  std::unordered_map<std::uint64_t, std::pair<int, int>> edges;
  edges.reserve(3 * m.triangles.size());
  std::vector<char> used(m.positions.size(), 0);
  UnionFind uf(m.positions.size());
  for (const Triangle& tri : m.triangles) {
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = tri[e], b = tri[(e + 1) % 3];
      const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      auto& [count, direction] = edges[key];
      ++count;
      direction += a < b ? 1 : -1;
      used[a] = 1;
      uf.unite(a, b);
    }
  }
  t.edges = edges.size();
  for (const auto& [key, cd] : edges) {
    if (cd.first == 1) ++t.boundary_edges;
    if (cd.first > 2) ++t.nonmanifold_edges;
    if (cd.first == 2 && cd.second != 0) ++t.misoriented_edges;
  }
  for (char u : used) t.unused_vertices += !u;

  std::map<std::tuple<float, float, float>, std::uint32_t> seen;
  for (std::uint32_t v = 0; v < m.positions.size(); ++v) {
    const Vec3& p = m.positions[v];
    if (!seen.emplace(std::make_tuple(p.x, p.y, p.z), v).second) ++t.duplicate_vertices;
  }

  // Euler characteristic per component: V_c − E_c + F_c.
  std::unordered_map<std::uint32_t, int> chi;
  for (std::uint32_t v = 0; v < m.positions.size(); ++v)
    if (used[v]) ++chi[uf.find(v)];
  for (const auto& [key, cd] : edges) chi[uf.find(std::uint32_t(key >> 32))] -= 1;
  for (const Triangle& tri : m.triangles) chi[uf.find(tri[0])] += 1;
  t.components = int(chi.size());
  for (const auto& [root, c] : chi) t.euler_per_component.push_back(c);
  std::sort(t.euler_per_component.begin(), t.euler_per_component.end());
  return t;
}

std::vector<float> min_angles(const Mesh& m) {
  std::vector<float> out;
  out.reserve(m.triangles.size());
  constexpr float kDeg = 57.29577951308232f;
  for (const Triangle& t : m.triangles) {
    float smallest = 180.0f;
    for (int c = 0; c < 3; ++c) {
      const Vec3 u = m.positions[t[(c + 1) % 3]] - m.positions[t[c]];
      const Vec3 w = m.positions[t[(c + 2) % 3]] - m.positions[t[c]];
      const float denom = norm(u) * norm(w);
      const float cosang = denom > 0 ? std::clamp(dot(u, w) / denom, -1.0f, 1.0f) : 1.0f;
      smallest = std::min(smallest, std::acos(cosang) * kDeg);
    }
    out.push_back(smallest);
  }
  return out;
}

}  // namespace surfdiff
