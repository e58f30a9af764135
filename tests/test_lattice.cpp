#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

#include "nodes/lattice.hpp"
#include "nodes/pair_lattice.hpp"
#include "nodes/unmapped_triangles.hpp"

using namespace surfdiff;

TEST(Lattice, CoveringIsAlignedToTheGlobalGridAndHoldsThePaddedBox) {
  const Lattice l = Lattice::covering({-3.3f, 0.2f, 10.0f}, {4.1f, 2.0f, 11.5f}, 0.5f, 1.0f);
  EXPECT_FLOAT_EQ(std::remainder(l.origin.x, 0.5f), 0.0f);
  EXPECT_FLOAT_EQ(std::remainder(l.origin.z, 0.5f), 0.0f);
  EXPECT_LE(l.origin.x, -4.3f);
  EXPECT_GE(l.origin.x + (l.nx - 1) * l.spacing, 5.1f);
  EXPECT_LE(l.origin.y, -0.8f);
  EXPECT_GE(l.origin.z + (l.nz - 1) * l.spacing, 12.5f);
}

TEST(ScalarField, TrilinearSamplingAndGradientAreExactForALinearField) {
  ScalarField f;
  f.lattice = Lattice::covering({0, 0, 0}, {4, 5, 6}, 1.0f, 0.0f);
  f.values.resize(f.lattice.voxels());
  auto lin = [](const Vec3& p) { return 2.0f * p.x - 3.0f * p.y + 0.5f * p.z + 1.0f; };
  for (int k = 0; k < f.lattice.nz; ++k)
    for (int j = 0; j < f.lattice.ny; ++j)
      for (int i = 0; i < f.lattice.nx; ++i) f.values[f.lattice.index(i, j, k)] = lin(f.lattice.node(i, j, k));
  for (const Vec3 p : {Vec3(0.3f, 1.7f, 2.2f), Vec3(3.9f, 4.99f, 0.01f), Vec3(2, 2, 2)}) {
    EXPECT_NEAR(f.sample(p), lin(p), 1e-4);
    const Vec3 g = f.gradient(p);
    EXPECT_NEAR(g.x, 2.0f, 1e-4);
    EXPECT_NEAR(g.y, -3.0f, 1e-4);
    EXPECT_NEAR(g.z, 0.5f, 1e-4);
  }
  // Outside the box the sample is clamped to the boundary, never wrapped.
  EXPECT_NEAR(f.sample({-5, 1, 1}), lin({0, 1, 1}), 1e-4);
  EXPECT_FALSE(f.contains({-5, 1, 1}));
  const std::vector<float> packed = f.packed_with_gradient();
  ASSERT_EQ(packed.size(), 4 * f.values.size());
  EXPECT_FLOAT_EQ(packed[4 * f.lattice.index(1, 2, 3) + 2], -3.0f);
}

// resample() computes a row's coordinates together; every node must still get what the plain
// node-by-node expression gives, field.sample(r^T (x − t)) inside field's box and 0 outside,
// bit for bit, on a turned lattice that reaches past field's box on every side.
TEST(ScalarField, ResampleEqualsTheNodeByNodeSampleBitForBit) {
  ScalarField f;
  f.lattice = Lattice::covering({-7.3f, 2.1f, -4.4f}, {9.8f, 15.2f, 6.6f}, 0.75f, 1.0f);
  f.values.resize(f.lattice.voxels());
  for (std::size_t n = 0; n < f.values.size(); ++n) f.values[n] = std::sin(0.37f * float(n)) + 0.01f * float(n % 97);
  RigidTransform R;  // a turn of 0.7 rad about (1, 2, 3)/|…| and a shift
  const float c = std::cos(0.7f), s = std::sin(0.7f), C = 1 - c;
  const float x = 1 / std::sqrt(14.0f), y = 2 / std::sqrt(14.0f), z = 3 / std::sqrt(14.0f);
  const float r[3][3] = {{c + x * x * C, x * y * C - z * s, x * z * C + y * s},
                         {y * x * C + z * s, c + y * y * C, y * z * C - x * s},
                         {z * x * C - y * s, z * y * C + x * s, c + z * z * C}};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) R.r[a][b] = r[a][b];
  R.t = Vec3(1.3f, -0.6f, 2.9f);
  const Lattice dest = Lattice::covering({-12.0f, -4.0f, -9.0f}, {14.0f, 19.0f, 12.0f}, 0.75f, 0.0f);
  const ScalarField out = resample(f, R, dest);
  ASSERT_EQ(out.values.size(), dest.voxels());
  std::size_t inside = 0, differ = 0;
  for (int k = 0; k < dest.nz; ++k)
    for (int j = 0; j < dest.ny; ++j)
      for (int i = 0; i < dest.nx; ++i) {
        const Vec3 q = R.apply_inverse(dest.node(i, j, k));
        const float want = f.contains(q) ? f.sample(q) : 0.0f;
        inside += f.contains(q);
        const float got = out.values[dest.index(i, j, k)];
        differ += std::memcmp(&want, &got, sizeof got) != 0;
      }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(inside, dest.voxels() / 10);
  EXPECT_LT(inside, dest.voxels());
  // Planes filled in slabs of any size, in any order, give the same field; ranges beyond the
  // lattice are cut to it, and an output not sized to its lattice is refused.
  for (int slab : {1, 3, 8, dest.nz + 5}) {
    ScalarField part;
    part.lattice = dest;
    part.values.assign(dest.voxels(), -1.0f);
    for (int k = (dest.nz - 1) / slab * slab; k >= 0; k -= slab) resample_planes(f, R, part, k, k + slab);
    EXPECT_EQ(std::memcmp(part.values.data(), out.values.data(), out.values.size() * sizeof(float)), 0) << slab;
  }
  ScalarField wrong;
  wrong.lattice = dest;
  EXPECT_THROW(resample_planes(f, R, wrong, 0, 1), std::invalid_argument);
}

// in_active_cell against its definition with std::floor, node by node over a lattice with one
// active cell in each corner and some inside: points on the faces, just inside and outside
// them (±tolerance), beyond the box on every side, and at random; tolerances below and above
// half a cell.
TEST(UnmappedTriangles, InActiveCellIsItsDefinitionAtTheFacesAndBeyond) {
  Lattice l;
  l.origin = {-2.0f, 1.0f, 0.5f}, l.spacing = 0.75f, l.nx = 6, l.ny = 5, l.nz = 4;
  const int cx = l.nx - 1, cy = l.ny - 1, cz = l.nz - 1;  // cells per axis
  std::vector<std::uint8_t> active(l.voxels(), 0);
  for (int k : {0, cz - 1})
    for (int j : {0, cy - 1})
      for (int i : {0, cx - 1}) active[l.index(i, j, k)] = 1;
  active[l.index(2, 1, 1)] = 1;
  auto reference = [&](const Vec3& p, float tol) {
    const Vec3 u = l.to_lattice(p);
    const int n[3] = {l.nx, l.ny, l.nz};
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0, int(std::floor(u[a] - tol)));
      hi[a] = std::min(n[a] - 2, int(std::floor(u[a] + tol)));
      if (lo[a] > hi[a]) return false;
    }
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int i = lo[0]; i <= hi[0]; ++i)
          if (active[l.index(i, j, k)]) return true;
    return false;
  };
  std::vector<float> coords;  // lattice coordinates along one axis
  for (float c = -2.0f; c <= 7.0f; c += 0.25f)
    for (float d : {-0.06f, -0.05f, -0.04f, 0.0f, 0.04f, 0.05f, 0.06f}) coords.push_back(c + d);
  std::size_t inside = 0, checked = 0;
  for (float tol : {0.0f, 0.05f, 0.3f, 1.2f})
    for (float x : coords)
      for (float y : {-1.05f, -0.05f, 0.0f, 0.5f, 1.0f, 3.0f, 3.95f, 4.0f, 4.05f, 9.0f})
        for (float z : {-0.05f, 0.0f, 1.5f, 2.97f, 3.0f, 3.03f}) {
          const Vec3 p = l.origin + Vec3(x, y, z) * l.spacing;
          const bool want = reference(p, tol);
          ASSERT_EQ(in_active_cell(p, l, active, tol), want) << x << " " << y << " " << z << " tol " << tol;
          inside += want, ++checked;
        }
  EXPECT_GT(inside, checked / 10);  // both answers are well represented
  EXPECT_LT(inside, checked * 9 / 10);
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(in_active_cell({inf, 0, 0}, l, active, 0.05f));
  EXPECT_FALSE(in_active_cell({std::nanf(""), 2, 1}, l, active, 0.05f));
  EXPECT_FALSE(in_active_cell({1e30f, 2, 1}, l, active, 0.05f));
  EXPECT_FALSE(in_active_cell({-1e30f, 2, 1}, l, active, 0.05f));
}
