// The pair comparison end to end (SPEC.md §13 cases and real pairs from ../shared/data).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "graph/pair_chain.hpp"
#include "nodes/ply.hpp"
#include "opencl/context.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

std::shared_ptr<ocl::Context> context() {
  static auto ctx = ocl::Context::create("auto");
  return ctx;
}

PairOptions options(float spacing) {
  PairOptions o;
  o.density.spacing = spacing;
  return o;
}

Structure first(const std::string& rel) { return read_structures(test::data(rel)).at(0); }

PairResult compare(const Structure& s, const Structure& t, const PairOptions& o) {
  const MemberProducts ms = prepare_member(s, o, o.potential.dx_source, context().get());
  const MemberProducts mt = prepare_member(t, o, o.potential.dx_target, context().get());
  return compare_pair(ms, mt, o, context().get());
}

// A synthetic structure: atoms with explicit radii (σ = radius with radius_scale 1).
Structure synthetic(const std::string& label, const std::vector<std::pair<Vec3, float>>& atoms) {
  Structure s;
  s.path = label, s.label = label, s.has_radii = true;
  for (const auto& [p, r] : atoms) {
    Atom a;
    a.position = p, a.radius = r, a.name = "C", a.element = "C", a.residue = "UNK";
    s.atoms.push_back(a);
  }
  return s;
}

RigidTransform some_motion() {
  // A rotation of 37° about (1, 2, 2)/3 and a translation.
  const double th = 37.0 * M_PI / 180.0, c = std::cos(th), s = std::sin(th);
  const double u[3] = {1.0 / 3, 2.0 / 3, 2.0 / 3};
  RigidTransform x;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double v = (i == j ? c : 0.0) + (1 - c) * u[i] * u[j];
      const int k = 3 - i - j;
      if (i != j) v += (((j - i + 3) % 3 == 1) ? -1.0 : 1.0) * s * u[k];
      x.r[i][j] = float(v);
    }
  x.t = Vec3(12.5f, -7.25f, 30.0f);
  return x;
}

}  // namespace

TEST(Pair, IdenticalInputGivesZeroDifferencesAndNothingUnmapped) {
  PairOptions o = options(1.0f);
  o.potential.kind = PotentialOptions::Kind::Coulomb;
  const Structure s = first("pqr_electrostatics/2LZT-ASP66.pqr");
  const PairResult r = compare(s, s, o);
  EXPECT_NEAR(r.alignment.rmsd, 0.0, 1e-4);
  // Kabsch on identical atoms gives the identity up to float rounding (≈1e-7), which moves
  // vertices by ≈1e-6 Å: D_phi is zero to that precision.
  EXPECT_LT(r.global.D_phi, 1e-4);
  EXPECT_EQ(r.global.D_sign, 0.0);
  EXPECT_LT(r.global.G, 0.05 * o.density.spacing);
  EXPECT_EQ(r.global.unmapped_triangles, 0u);
  EXPECT_EQ(r.global.unmapped_area, 0.0);
  // Without the alignment the original vertices do not move at all; the midpoints added by
  // the refinement are transported onto T and backtracked, each ending within the mapping's
  // freeze bound, which leaves differences at the 1e-6 level.
  o.align = false;
  const PairResult exact = compare(s, s, o);
  for (std::size_t v = 0; v < exact.source_vertices; ++v) {
    ASSERT_EQ(exact.local.g[v], 0.0f);
    ASSERT_EQ(exact.local.d_phi[v], 0.0f);
  }
  EXPECT_LT(exact.global.D_phi, 1e-4);
  EXPECT_EQ(exact.global.D_sign, 0.0);
  EXPECT_LT(exact.global.G, 1e-5);
  EXPECT_EQ(exact.global.unmapped_triangles, 0u);
}

TEST(Pair, ARigidlyMovedCopyIsTheSameAfterAlignment) {
  PairOptions o = options(1.0f);
  o.potential.kind = PotentialOptions::Kind::Coulomb;
  const Structure s = first("pqr_electrostatics/2LZT-ASP66.pqr");
  const Structure moved = transformed(s, some_motion());
  const PairResult r = compare(moved, s, o);
  std::printf("moved copy: RMSD %.2e, D_phi %.4f, D_sign %.4f, G %.4f, unmapped %.3f %%\n",
              r.alignment.rmsd, r.global.D_phi, r.global.D_sign, r.global.G, 100 * r.global.unmapped_fraction);
  EXPECT_LT(r.alignment.rmsd, 1e-3);
  EXPECT_LT(r.global.G, 0.05 * o.density.spacing);
  EXPECT_LT(r.global.unmapped_fraction, 1e-3);
  // The potential is sampled in each member's own frame, so the moved copy's differs only by
  // where its surface, extracted on a lattice rotated against the molecule, puts the vertices
  // (≈0.02 Å, and the Coulomb potential is steep near atoms): 0.07 kT/e here, against 0.51 for
  // the one-proton change of the lysozyme pair below.
  EXPECT_LT(r.global.D_phi, 0.1);
  EXPECT_LT(r.global.D_sign, 0.01);
}

TEST(Pair, SphereOntoConcentricSphereTravelsTheRadiusDifference) {
  for (float spacing : {1.0f, 0.5f}) {
    PairOptions o = options(spacing);
    o.align = false;
    const float k = std::sqrt(2.0f * std::log(2.0f));  // surface radius / σ at iso 0.5
    const Vec3 c(0.3f, -0.2f, 0.1f);
    for (auto [r_s, r_t] : {std::pair{2.0f, 2.5f}, std::pair{3.0f, 2.2f}}) {
      const PairResult r = compare(synthetic("S", {{c, r_s / k}}), synthetic("T", {{c, r_t / k}}), o);
      float worst = 0, worst_radius = 0;
      for (std::size_t v = 0; v < r.mapped.positions.size(); ++v) {
        worst = std::max(worst, std::fabs(r.local.g[v] - std::fabs(r_t - r_s)));
        // The trilinear level set of T's lattice is the sphere up to interpolation error.
        worst_radius = std::max(worst_radius, std::fabs(norm(r.mapped.positions[v] - c) - r_t));
      }
      std::printf("  max | |x - c| - R | of mapped vertices: %.4f A\n", worst_radius);
      EXPECT_LT(worst_radius, 0.15f * spacing);
      std::printf("sphere %.1f -> %.1f A at spacing %.2f: G %.4f (exact %.4f), max |g - |R-r|| %.4f A, unmapped %.3f %%\n",
                  r_s, r_t, spacing, r.global.G, std::fabs(r_t - r_s), worst, 100 * r.global.unmapped_fraction);
      EXPECT_LE(worst, 0.1f * spacing);
      EXPECT_EQ(r.global.unmapped_triangles, 0u);
    }
  }
}

TEST(Pair, SphereAndTorusLeaveUnmappedAreaBothWays) {
  PairOptions o = options(0.5f);
  o.align = false;
  std::vector<std::pair<Vec3, float>> ring;
  for (int a = 0; a < 40; ++a) {
    const float th = float(a) * 2.0f * float(M_PI) / 40.0f;
    ring.push_back({Vec3(6.0f * std::cos(th), 6.0f * std::sin(th), 0.0f), 1.6f});
  }
  const Structure torus = synthetic("torus", ring);
  const Structure sphere = synthetic("sphere", {{Vec3(0, 0, 0), 5.5f}});
  const PairResult st = compare(sphere, torus, o);
  const PairResult ts = compare(torus, sphere, o);
  std::printf("sphere->torus: unmapped %.1f %% (G %.3f); torus->sphere: unmapped %.1f %% (G %.3f)\n",
              100 * st.global.unmapped_fraction, st.global.G, 100 * ts.global.unmapped_fraction, ts.global.G);
  EXPECT_GT(st.global.unmapped_area, 0.0);
  EXPECT_GT(ts.global.unmapped_area, 0.0);
  EXPECT_LT(st.global.unmapped_fraction, 0.9);  // the outer parts map
}

TEST(Pair, LysozymeProtonationChangesThePotentialAroundResidue66) {
  PairOptions o = options(1.0f);
  o.potential.kind = PotentialOptions::Kind::Coulomb;
  const Structure ash = first("pqr_electrostatics/2LZT-ASH66.pqr");
  const Structure asp = first("pqr_electrostatics/2LZT-ASP66.pqr");
  const PairResult r = compare(ash, asp, o);
  std::printf("2LZT ASH66 -> ASP66: G %.4f, D_phi %.4f, D_sign %.4f\n", r.global.G, r.global.D_phi, r.global.D_sign);
  EXPECT_LT(r.global.G, 0.05);
  EXPECT_GT(r.global.D_phi, 0.05);
  // The 1 % of vertices with the largest d_phi lie near residue 66.
  std::vector<std::size_t> order(r.mapped.positions.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r.local.d_phi[a] > r.local.d_phi[b]; });
  auto distance_to_66 = [&](const Vec3& p) {
    float best = 1e9f;
    for (const Atom& a : asp.atoms)
      if (a.seqid == 66) best = std::min(best, norm(a.position - p));
    return best;
  };
  const std::size_t top = order.size() / 100;
  std::size_t near = 0;
  for (std::size_t i = 0; i < top; ++i) near += distance_to_66(r.mapped.positions[order[i]]) < 8.0f;
  std::size_t near_all = 0;
  for (std::size_t v = 0; v < order.size(); ++v) near_all += distance_to_66(r.mapped.positions[v]) < 8.0f;
  std::printf("top 1 %% d_phi vertices within 8 A of residue 66: %zu of %zu (all vertices: %.1f %%)\n", near,
              top, 100.0 * double(near_all) / double(order.size()));
  EXPECT_GT(double(near) / double(top), 0.9);
  EXPECT_LT(double(near_all) / double(order.size()), 0.2);
}

TEST(Pair, OrderingOnRealPairsAndNearSymmetry) {
  PairOptions o = options(1.0f);
  o.potential.kind = PotentialOptions::Kind::Coulomb;
  const PairResult fkbp = compare(first("pqr_electrostatics/1d7h-min.pqr"), first("pqr_electrostatics/1d7i-min.pqr"), o);
  const PairResult fkbp_back = compare(first("pqr_electrostatics/1d7i-min.pqr"), first("pqr_electrostatics/1d7h-min.pqr"), o);
  o.potential.kind = PotentialOptions::Kind::None;
  const PairResult adk = compare(first("adk/adk_open.pdb"), first("adk/adk_closed.pdb"), o);
  std::printf("G(adk open, closed) %.3f, G(1d7h, 1d7i) %.3f, G(1d7i, 1d7h) %.3f; D_phi %.3f vs %.3f\n",
              adk.global.G, fkbp.global.G, fkbp_back.global.G, fkbp.global.D_phi, fkbp_back.global.D_phi);
  EXPECT_GT(adk.global.G, fkbp.global.G);
  auto agree = [](double a, double b) { return std::fabs(a - b) <= 0.2 * std::max(a, b); };
  EXPECT_TRUE(agree(fkbp.global.G, fkbp_back.global.G));
  EXPECT_TRUE(agree(fkbp.global.D_phi, fkbp_back.global.D_phi));
  EXPECT_TRUE(agree(fkbp.global.D_sign, fkbp_back.global.D_sign));
}

TEST(Pair, ResultsAreIdenticalRunToRun) {
  PairOptions o = options(1.0f);
  o.potential.kind = PotentialOptions::Kind::Coulomb;
  const Structure a = first("pqr_electrostatics/1d7h-min.pqr"), b = first("pqr_electrostatics/1d7i-min.pqr");
  const PairResult r1 = compare(a, b, o), r2 = compare(a, b, o);
  EXPECT_EQ(r1.global.D_phi, r2.global.D_phi);
  EXPECT_EQ(r1.global.D_sign, r2.global.D_sign);
  EXPECT_EQ(r1.global.G, r2.global.G);
  ASSERT_EQ(r1.mapped.positions.size(), r2.mapped.positions.size());
  for (std::size_t v = 0; v < r1.mapped.positions.size(); ++v) ASSERT_EQ(r1.mapped.positions[v], r2.mapped.positions[v]);
}
