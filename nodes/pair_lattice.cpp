#include "nodes/pair_lattice.hpp"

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

ScalarField resample(const ScalarField& field, const RigidTransform& to_dest, const Lattice& dest) {
  ScalarField out;
  out.lattice = dest;
  out.values.assign(dest.voxels(), 0.0f);
  for (int k = 0; k < dest.nz; ++k)
    for (int j = 0; j < dest.ny; ++j)
      for (int i = 0; i < dest.nx; ++i) {
        const Vec3 p = to_dest.apply_inverse(dest.node(i, j, k));
        if (field.contains(p)) out.values[dest.index(i, j, k)] = field.sample(p);
      }
  return out;
}

}  // namespace surfdiff
