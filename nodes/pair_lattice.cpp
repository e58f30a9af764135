#include "nodes/pair_lattice.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace surfdiff {

Lattice pair_lattice(const Lattice& target_lattice, const std::vector<DensityAtom>& source_atoms,
                     const RigidTransform& source_to_target, const DensityOptions& o) {
  std::vector<DensityAtom> moved = source_atoms;
  for (DensityAtom& a : moved) a.position = source_to_target.apply(a.position);
  return union_lattice(target_lattice, density_lattice(moved, o));
}

ScalarField embed(const ScalarField& field, const Lattice& dest) {
  const Lattice& src = field.lattice;
  if (std::fabs(src.spacing - dest.spacing) > 1e-6f * src.spacing)
    throw std::invalid_argument("embed: lattices of different spacing");
  ScalarField out;
  out.lattice = dest;
  out.values.assign(dest.voxels(), 0.0f);
  const int di = int(std::lround((src.origin.x - dest.origin.x) / dest.spacing));
  const int dj = int(std::lround((src.origin.y - dest.origin.y) / dest.spacing));
  const int dk = int(std::lround((src.origin.z - dest.origin.z) / dest.spacing));
  for (int k = 0; k < src.nz; ++k) {
    const int kk = k + dk;
    if (kk < 0 || kk >= dest.nz) continue;
    for (int j = 0; j < src.ny; ++j) {
      const int jj = j + dj;
      if (jj < 0 || jj >= dest.ny) continue;
      for (int i = 0; i < src.nx; ++i) {
        const int ii = i + di;
        if (ii < 0 || ii >= dest.nx) continue;
        out.values[dest.index(ii, jj, kk)] = field.values[src.index(i, j, k)];
      }
    }
  }
  return out;
}

namespace {

// field.sample(p) where field.contains(p), else 0: the same test and the same trilinear
// arithmetic, with p taken to lattice coordinates once (inside, locate()'s clamps do nothing).
inline float sample_inside(const ScalarField& field, const Vec3& p) {
  const Lattice& l = field.lattice;
  const Vec3 u = l.to_lattice(p);
  if (!(u.x >= 0 && u.y >= 0 && u.z >= 0 && u.x <= l.nx - 1 && u.y <= l.ny - 1 && u.z <= l.nz - 1)) return 0.0f;
  auto cell = [](float c, int n, int& i, float& f) {
    if (n < 2) {
      i = 0, f = 0;
      return;
    }
    i = std::min(static_cast<int>(c), n - 2);
    f = c - float(i);
  };
  int i, j, k;
  float fx, fy, fz;
  cell(u.x, l.nx, i, fx), cell(u.y, l.ny, j, fy), cell(u.z, l.nz, k, fz);
  const std::size_t sx = l.nx > 1 ? 1 : 0, sy = l.ny > 1 ? std::size_t(l.nx) : 0,
                    sz = l.nz > 1 ? std::size_t(l.nx) * std::size_t(l.ny) : 0;
  const float* v = field.values.data() + l.index(i, j, k);
  const float c00 = v[0] * (1 - fx) + v[sx] * fx;
  const float c10 = v[sy] * (1 - fx) + v[sy + sx] * fx;
  const float c01 = v[sz] * (1 - fx) + v[sz + sx] * fx;
  const float c11 = v[sz + sy] * (1 - fx) + v[sz + sy + sx] * fx;
  const float c0 = c00 * (1 - fy) + c10 * fy;
  const float c1 = c01 * (1 - fy) + c11 * fy;
  return c0 * (1 - fz) + c1 * fz;
}

}  // namespace

ScalarField resample(const ScalarField& field, const RigidTransform& to_dest, const Lattice& dest) {
  ScalarField out;
  out.lattice = dest;
  out.values.resize(dest.voxels());
  float* o = out.values.data();
  for (int k = 0; k < dest.nz; ++k)
    for (int j = 0; j < dest.ny; ++j)
      for (int i = 0; i < dest.nx; ++i) *o++ = sample_inside(field, to_dest.apply_inverse(dest.node(i, j, k)));
  return out;
}

}  // namespace surfdiff
