// The optimised OpenCL pair chain against the plain serial reference (ctx == nullptr) on the
// benchmark pairs: D_phi, D_sign and G must agree within 1 % (issue 6: optimisations must not
// change the descriptors).
#include <gtest/gtest.h>

#include <cmath>

#include "graph/pair_chain.hpp"
#include "nodes/coulomb_potential.hpp"
#include "nodes/opendx.hpp"
#include "opencl/context.hpp"
#include "test_support.hpp"

namespace surfdiff {
namespace {

// A screened Coulomb potential from formal charges of ionisable side chains, tabulated on a
// 1 Å grid (the benchmark's attribute: PDB inputs carry no charges).
std::shared_ptr<const ScalarAttribute> formal_charge_map(const Structure& s) {
  std::vector<Atom> charged;
  for (const Atom& a : s.atoms) {
    float q = 0;
    if (a.residue == "ASP" && (a.name == "OD1" || a.name == "OD2")) q = -0.5f;
    else if (a.residue == "GLU" && (a.name == "OE1" || a.name == "OE2")) q = -0.5f;
    else if (a.residue == "LYS" && a.name == "NZ") q = 1.0f;
    else if (a.residue == "ARG" && (a.name == "NH1" || a.name == "NH2")) q = 0.5f;
    if (q == 0) continue;
    charged.push_back(a);
    charged.back().charge = q;
  }
  Vec3 lo(1e30f, 1e30f, 1e30f), hi(-1e30f, -1e30f, -1e30f);
  for (const Atom& a : s.atoms) lo = min(lo, a.position), hi = max(hi, a.position);
  GridMap map;
  map.origin = lo - Vec3(12, 12, 12);
  map.delta = Vec3(1, 1, 1);
  map.nx = int(std::ceil(hi.x - lo.x + 24)) + 1;
  map.ny = int(std::ceil(hi.y - lo.y + 24)) + 1;
  map.nz = int(std::ceil(hi.z - lo.z + 24)) + 1;
  std::vector<Vec3> points;
  for (int k = 0; k < map.nz; ++k)
    for (int j = 0; j < map.ny; ++j)
      for (int i = 0; i < map.nx; ++i) points.push_back(map.origin + Vec3(float(i), float(j), float(k)));
  coulomb_potential(charged, points, map.values);
  return grid_attribute(std::move(map), "formal charges");
}

struct Pair {
  const char* source;
  const char* target;
};

class OptimisedDescriptors : public ::testing::TestWithParam<Pair> {};

GlobalDescriptors run(const Structure& S, const Structure& T, const PairOptions& o, const ocl::Context* ctx) {
  MemberProducts ms = prepare_member(S, o, "", ctx), mt = prepare_member(T, o, "", ctx);
  ms.potential = formal_charge_map(S);
  mt.potential = formal_charge_map(T);
  return compare_pair(ms, mt, o, ctx, false).global;
}

TEST_P(OptimisedDescriptors, MatchSerialReferenceWithinOnePercent) {
  const Pair p = GetParam();
  const Structure S = read_structures(test::data(p.source)).front();
  const Structure T = read_structures(test::data(p.target)).front();
  PairOptions o;
  o.density.spacing = 1.0f;  // the paper's Table 1 scale
  o.potential.kind = PotentialOptions::Kind::None;
  auto ctx = ocl::Context::create("auto");
  const GlobalDescriptors ref = run(S, T, o, nullptr);
  const GlobalDescriptors opt = run(S, T, o, ctx.get());
  ASSERT_TRUE(ref.has_attribute && opt.has_attribute);
  // The descriptors are non-trivial here (different conformations / homologues).
  EXPECT_GT(ref.G, 0.05);
  EXPECT_GT(ref.D_phi, 0.01);
  EXPECT_NEAR(opt.D_phi, ref.D_phi, 0.01 * std::fabs(ref.D_phi));
  EXPECT_NEAR(opt.D_sign, ref.D_sign, 0.01 * std::fabs(ref.D_sign));
  EXPECT_NEAR(opt.G, ref.G, 0.01 * std::fabs(ref.G));
  EXPECT_NEAR(opt.unmapped_fraction, ref.unmapped_fraction, 0.01);
  std::printf("%s -> %s: D_phi %.5f / %.5f  D_sign %.5f / %.5f  G %.5f / %.5f (reference / OpenCL)\n",
              p.source, p.target, ref.D_phi, opt.D_phi, ref.D_sign, opt.D_sign, ref.G, opt.G);
}

INSTANTIATE_TEST_SUITE_P(BenchmarkPairs, OptimisedDescriptors,
                         ::testing::Values(Pair{"calb/1tca.pdb", "calb/1tca_md_frame2050.pdb"},
                                           Pair{"tim/1if2.pdb", "tim/4mkn.pdb"},
                                           Pair{"adk/adk_open.pdb", "adk/adk_closed.pdb"}));

}  // namespace
}  // namespace surfdiff
