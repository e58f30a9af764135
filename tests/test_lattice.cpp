#include <gtest/gtest.h>

#include <cmath>

#include "nodes/lattice.hpp"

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
