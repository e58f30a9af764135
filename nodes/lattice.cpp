#include "nodes/lattice.hpp"

#include <algorithm>
#include <cmath>

namespace surfdiff {

Lattice Lattice::covering(const Vec3& lo, const Vec3& hi, float spacing, float pad) {
  Lattice l;
  l.spacing = spacing;
  int first[3], last[3];
  for (int a = 0; a < 3; ++a) {
    first[a] = static_cast<int>(std::floor((lo[a] - pad) / spacing));
    last[a] = static_cast<int>(std::ceil((hi[a] + pad) / spacing));
  }
  l.origin = Vec3(first[0] * spacing, first[1] * spacing, first[2] * spacing);
  l.nx = last[0] - first[0] + 1;
  l.ny = last[1] - first[1] + 1;
  l.nz = last[2] - first[2] + 1;
  return l;
}

namespace {

// Splits a continuous lattice coordinate into a clamped cell index and fraction (NaN → 0).
inline void locate(float u, int n, int& i, float& f) {
  if (n < 2) { i = 0; f = 0; return; }
  u = std::fmin(std::fmax(u, 0.0f), float(n - 1));
  i = std::min(static_cast<int>(u), n - 2);
  f = u - float(i);
}

}  // namespace

Lattice::Cell Lattice::cell_of(const Vec3& p) const {
  const Vec3 u = to_lattice(p);
  Cell c;
  locate(u.x, nx, c.i, c.fx);
  locate(u.y, ny, c.j, c.fy);
  locate(u.z, nz, c.k, c.fz);
  c.i1 = std::min(c.i + 1, nx - 1), c.j1 = std::min(c.j + 1, ny - 1), c.k1 = std::min(c.k + 1, nz - 1);
  return c;
}

float ScalarField::sample(const Vec3& p) const {
  const auto [i, j, k, i1, j1, k1, fx, fy, fz] = lattice.cell_of(p);
  const float c00 = at(i, j, k) * (1 - fx) + at(i1, j, k) * fx;
  const float c10 = at(i, j1, k) * (1 - fx) + at(i1, j1, k) * fx;
  const float c01 = at(i, j, k1) * (1 - fx) + at(i1, j, k1) * fx;
  const float c11 = at(i, j1, k1) * (1 - fx) + at(i1, j1, k1) * fx;
  const float c0 = c00 * (1 - fy) + c10 * fy;
  const float c1 = c01 * (1 - fy) + c11 * fy;
  return c0 * (1 - fz) + c1 * fz;
}

namespace {

// ∂f/∂axis at node (i, j, k), per Å.
inline float node_derivative(const ScalarField& f, int i, int j, int k, int axis) {
  const Lattice& l = f.lattice;
  int n = axis == 0 ? l.nx : (axis == 1 ? l.ny : l.nz);
  int c = axis == 0 ? i : (axis == 1 ? j : k);
  if (n < 2) return 0.0f;
  int lo = std::max(c - 1, 0), hi = std::min(c + 1, n - 1);
  auto value = [&](int cc) {
    return axis == 0 ? f.at(cc, j, k) : (axis == 1 ? f.at(i, cc, k) : f.at(i, j, cc));
  };
  return (value(hi) - value(lo)) / (float(hi - lo) * l.spacing);
}

}  // namespace

Vec3 ScalarField::gradient(const Vec3& p) const {
  const Vec3 u = lattice.to_lattice(p);
  int i, j, k;
  float fx, fy, fz;
  locate(u.x, lattice.nx, i, fx);
  locate(u.y, lattice.ny, j, fy);
  locate(u.z, lattice.nz, k, fz);
  Vec3 g;
  for (int c = 0; c < 8; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    const int ii = std::min(i + di, lattice.nx - 1), jj = std::min(j + dj, lattice.ny - 1),
              kk = std::min(k + dk, lattice.nz - 1);
    const float w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy) * (dk ? fz : 1 - fz);
    g += Vec3(node_derivative(*this, ii, jj, kk, 0), node_derivative(*this, ii, jj, kk, 1),
              node_derivative(*this, ii, jj, kk, 2)) * w;
  }
  return g;
}

std::vector<float> ScalarField::packed_with_gradient() const {
  std::vector<float> out(values.size() * 4);
  pack_with_gradient(out.data());
  return out;
}

void ScalarField::pack_with_gradient(float* out) const {
  // Row by row with direct strides (the same differences as node_derivative(): central inside,
  // one-sided at the boundary, 0 along an axis of one node).
  const Lattice& l = lattice;
  const std::size_t sy = std::size_t(l.nx), sz = std::size_t(l.nx) * std::size_t(l.ny);
  const float h = l.spacing;
  for (int k = 0; k < l.nz; ++k)
    for (int j = 0; j < l.ny; ++j) {
      const std::size_t row = std::size_t(j) * sy + std::size_t(k) * sz;
      const int jlo = std::max(j - 1, 0), jhi = std::min(j + 1, l.ny - 1);
      const int klo = std::max(k - 1, 0), khi = std::min(k + 1, l.nz - 1);
      const float dy = float(jhi - jlo) * h, dz = float(khi - klo) * h;
      const float* ylo = &values[std::size_t(jlo) * sy + std::size_t(k) * sz];
      const float* yhi = &values[std::size_t(jhi) * sy + std::size_t(k) * sz];
      const float* zlo = &values[std::size_t(j) * sy + std::size_t(klo) * sz];
      const float* zhi = &values[std::size_t(j) * sy + std::size_t(khi) * sz];
      const float* f = &values[row];
      float* o = out + 4 * row;
      for (int i = 0; i < l.nx; ++i) {
        const int ilo = std::max(i - 1, 0), ihi = std::min(i + 1, l.nx - 1);
        o[4 * i + 0] = f[i];
        o[4 * i + 1] = l.nx < 2 ? 0.0f : (f[ihi] - f[ilo]) / (float(ihi - ilo) * h);
        o[4 * i + 2] = l.ny < 2 ? 0.0f : (yhi[i] - ylo[i]) / dy;
        o[4 * i + 3] = l.nz < 2 ? 0.0f : (zhi[i] - zlo[i]) / dz;
      }
    }
}

std::uint64_t content_hash(const float* f, std::size_t n) {
  std::uint64_t h[4] = {1469598103934665603ull, 1099511628211ull, 7809847782465536322ull, 2ull};
  const std::uint32_t* u = reinterpret_cast<const std::uint32_t*>(f);
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (int l = 0; l < 4; ++l) h[l] = (h[l] ^ u[i + std::size_t(l)]) * 1099511628211ull;
  for (; i < n; ++i) h[0] = (h[0] ^ u[i]) * 1099511628211ull;
  return h[0] ^ (h[1] * 31) ^ (h[2] * 961) ^ (h[3] * 29791) ^ n;
}

bool ScalarField::contains(const Vec3& p) const {
  const Vec3 u = lattice.to_lattice(p);
  return u.x >= 0 && u.y >= 0 && u.z >= 0 && u.x <= lattice.nx - 1 && u.y <= lattice.ny - 1 &&
         u.z <= lattice.nz - 1;
}

void sample_packed(const float* packed, const Lattice& l, const Vec3& p, float out[4]) {
  const Vec3 u = l.to_lattice(p);
  int i, j, k;
  float fx, fy, fz;
  locate(u.x, l.nx, i, fx);
  locate(u.y, l.ny, j, fy);
  locate(u.z, l.nz, k, fz);
  const std::size_t sx = 1, sy = std::size_t(l.nx), sz = std::size_t(l.nx) * l.ny;
  const std::size_t n = l.index(i, j, k);
  const std::size_t ox = l.nx > 1 ? sx : 0, oy = l.ny > 1 ? sy : 0, oz = l.nz > 1 ? sz : 0;
  for (int c = 0; c < 4; ++c) {
    auto v = [&](std::size_t node) { return packed[4 * node + std::size_t(c)]; };
    const float c00 = v(n) + (v(n + ox) - v(n)) * fx;
    const float c10 = v(n + oy) + (v(n + oy + ox) - v(n + oy)) * fx;
    const float c01 = v(n + oz) + (v(n + oz + ox) - v(n + oz)) * fx;
    const float c11 = v(n + oz + oy) + (v(n + oz + oy + ox) - v(n + oz + oy)) * fx;
    const float c0 = c00 + (c10 - c00) * fy;
    const float c1 = c01 + (c11 - c01) * fy;
    out[c] = c0 + (c1 - c0) * fz;
  }
}

}  // namespace surfdiff
