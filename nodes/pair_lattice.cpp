#include "nodes/pair_lattice.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace surfdiff {

Lattice pair_lattice(const Lattice& target_lattice, const std::vector<DensityAtom>& source_atoms,
                     const RigidTransform& source_to_target, const DensityOptions& o) {
  std::vector<DensityAtom> moved = source_atoms;
  for (DensityAtom& a : moved) a.position = source_to_target.apply(a.position);
  return union_lattice(target_lattice, density_lattice(moved, o));
}

namespace {

// Copies the per-node values of src (a lattice of dest's spacing whose nodes are dest's) into
// their places in out (dest.voxels() values), row by row.
template <class T>
void embed_values(const Lattice& src, const std::vector<T>& values, const Lattice& dest, std::vector<T>& out) {
  if (std::fabs(src.spacing - dest.spacing) > 1e-6f * src.spacing)
    throw std::invalid_argument("embed: lattices of different spacing");
  const int di = int(std::lround((src.origin.x - dest.origin.x) / dest.spacing));
  const int dj = int(std::lround((src.origin.y - dest.origin.y) / dest.spacing));
  const int dk = int(std::lround((src.origin.z - dest.origin.z) / dest.spacing));
  const int i0 = std::max(0, -di), i1 = std::min(src.nx, dest.nx - di);  // src columns that land in dest
  if (i0 >= i1) return;
  for (int k = 0; k < src.nz; ++k) {
    const int kk = k + dk;
    if (kk < 0 || kk >= dest.nz) continue;
    for (int j = 0; j < src.ny; ++j) {
      const int jj = j + dj;
      if (jj < 0 || jj >= dest.ny) continue;
      const auto from = values.begin() + std::ptrdiff_t(src.index(i0, j, k));
      std::copy(from, from + (i1 - i0), out.begin() + std::ptrdiff_t(dest.index(i0 + di, jj, kk)));
    }
  }
}

}  // namespace

ScalarField embed(const ScalarField& field, const Lattice& dest) {
  ScalarField out;
  out.lattice = dest;
  out.values.assign(dest.voxels(), 0.0f);
  embed_values(field.lattice, field.values, dest, out.values);
  return out;
}

// Every cell of the embedded field that reaches beyond field's box has its corners on field's
// faces or outside it (value 0); with every face node below iso (and iso > 0) all those corners
// are outside the surface, so such cells are inactive, and the others have field's own corners.
std::vector<std::uint8_t> embed_active_cells(const ScalarField& field, const std::vector<std::uint8_t>& active,
                                             float active_iso, const ScalarField& embedded, float iso) {
  const Lattice& l = field.lattice;
  bool faces_below = iso > 0 && active_iso == iso && active.size() == l.voxels() && l.nx > 1 && l.ny > 1 && l.nz > 1;
  for (int k = 0; faces_below && k < l.nz; ++k)
    for (int j = 0; faces_below && j < l.ny; ++j) {
      const bool face_row = k == 0 || k == l.nz - 1 || j == 0 || j == l.ny - 1;
      for (int i = 0; i < l.nx; i += face_row ? 1 : l.nx - 1)
        if (!(field.at(i, j, k) < iso)) faces_below = false;
    }
  if (!faces_below) return active_cells(embedded, iso);
  std::vector<std::uint8_t> out(embedded.lattice.voxels(), 0);
  embed_values(l, active, embedded.lattice, out);
  return out;
}

namespace {

// Trilinear interpolation of field at lattice coordinates u inside its box (ScalarField::sample's
// arithmetic; inside, locate()'s clamps do nothing).
inline float trilinear_inside(const ScalarField& field, float ux, float uy, float uz) {
  const Lattice& l = field.lattice;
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
  cell(ux, l.nx, i, fx), cell(uy, l.ny, j, fy), cell(uz, l.nz, k, fz);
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

// Node x of dest goes to q = r^T (x − t), then to field's lattice coordinates (q − o) / Δ, and
// is sampled where field.contains(q), else 0: field.sample()'s test and arithmetic. The same
// float expressions as apply_inverse(dest.node(i, j, k)) evaluated node by node, arranged so
// that a row's coordinates are computed together: along a row only x − t.x changes, and each
// component of q is (r_0c·(x − t.x) + r_1c·(y − t.y)) + r_2c·(z − t.z) in that order, so the
// products r_0c·(x − t.x) are tabulated once per lattice and the other two once per row.
ScalarField resample(const ScalarField& field, const RigidTransform& to_dest, const Lattice& dest) {
  ScalarField out;
  out.lattice = dest;
  out.values.resize(dest.voxels());
  resample_planes(field, to_dest, out, 0, dest.nz);
  return out;
}

void resample_planes(const ScalarField& field, const RigidTransform& to_dest, ScalarField& out, int k_begin,
                     int k_end) {
  const Lattice& dest = out.lattice;
  if (out.values.size() != dest.voxels()) throw std::invalid_argument("resample_planes: out is not sized to its lattice");
  k_begin = std::max(k_begin, 0), k_end = std::min(k_end, dest.nz);
  const Lattice& l = field.lattice;
  const float(&r)[3][3] = to_dest.r;
  const std::size_t nx = std::size_t(dest.nx);
  std::vector<float> ax(nx), ay(nx), az(nx), ux(nx), uy(nx), uz(nx);
  for (std::size_t i = 0; i < nx; ++i) {
    const float dx = (dest.origin.x + float(i) * dest.spacing) - to_dest.t.x;
    ax[i] = r[0][0] * dx, ay[i] = r[0][1] * dx, az[i] = r[0][2] * dx;
  }
  const float top_x = float(l.nx - 1), top_y = float(l.ny - 1), top_z = float(l.nz - 1);
  for (int k = k_begin; k < k_end; ++k) {
    const float dz = (dest.origin.z + float(k) * dest.spacing) - to_dest.t.z;
    const float zx = r[2][0] * dz, zy = r[2][1] * dz, zz = r[2][2] * dz;
    float* o = out.values.data() + dest.index(0, 0, k);
    for (int j = 0; j < dest.ny; ++j, o += nx) {
      const float dy = (dest.origin.y + float(j) * dest.spacing) - to_dest.t.y;
      const float yx = r[1][0] * dy, yy = r[1][1] * dy, yz = r[1][2] * dy;
      for (std::size_t i = 0; i < nx; ++i) {  // vectorises: no gathers, no branches
        ux[i] = (((ax[i] + yx) + zx) - l.origin.x) / l.spacing;
        uy[i] = (((ay[i] + yy) + zy) - l.origin.y) / l.spacing;
        uz[i] = (((az[i] + yz) + zz) - l.origin.z) / l.spacing;
      }
      for (std::size_t i = 0; i < nx; ++i) {
        const bool inside = ux[i] >= 0 && uy[i] >= 0 && uz[i] >= 0 && ux[i] <= top_x && uy[i] <= top_y &&
                            uz[i] <= top_z;
        o[i] = inside ? trilinear_inside(field, ux[i], uy[i], uz[i]) : 0.0f;
      }
    }
  }
}

}  // namespace surfdiff
