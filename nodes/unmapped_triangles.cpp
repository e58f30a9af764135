#include "nodes/unmapped_triangles.hpp"

#include <cmath>

namespace surfdiff {

bool in_active_cell(const Vec3& p, const Lattice& l, const std::vector<std::uint8_t>& active,
                    float tolerance) {
  const Vec3 u = l.to_lattice(p);
  if (!std::isfinite(u.x) || !std::isfinite(u.y) || !std::isfinite(u.z)) return false;
  int lo[3], hi[3];
  const int n[3] = {l.nx, l.ny, l.nz};
  for (int a = 0; a < 3; ++a) {
    lo[a] = cell_floor(u[a] - tolerance, n[a]);
    hi[a] = cell_floor(u[a] + tolerance, n[a]);
    if (lo[a] < 0) lo[a] = 0;
    if (hi[a] > n[a] - 2) hi[a] = n[a] - 2;
    if (lo[a] > hi[a]) return false;  // outside the lattice
  }
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i)
        if (active[l.index(i, j, k)]) return true;
  return false;
}

std::vector<std::uint8_t> unmapped_triangles(const Mesh& mapped, const Lattice& lattice,
                                             const std::vector<std::uint8_t>& target_active,
                                             const UnmappedOptions& o) {
  std::vector<std::uint8_t> vertex_ok(mapped.positions.size());
  for (std::size_t v = 0; v < mapped.positions.size(); ++v)
    vertex_ok[v] = in_active_cell(mapped.positions[v], lattice, target_active, o.tolerance);
  std::vector<std::uint8_t> unmapped(mapped.triangles.size());
  for (std::size_t t = 0; t < mapped.triangles.size(); ++t) {
    const Triangle& tri = mapped.triangles[t];
    const Vec3 centroid =
        (mapped.positions[tri[0]] + mapped.positions[tri[1]] + mapped.positions[tri[2]]) / 3.0f;
    unmapped[t] = !(vertex_ok[tri[0]] && vertex_ok[tri[1]] && vertex_ok[tri[2]] &&
                    in_active_cell(centroid, lattice, target_active, o.tolerance));
  }
  return unmapped;
}

}  // namespace surfdiff
