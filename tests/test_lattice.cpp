#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "nodes/lattice.hpp"
#include "nodes/pair_lattice.hpp"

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
}
