// Two-way GVF (SPEC §6): the defining update (Eq. 5) recomputed on the CPU, border forces,
// OpenCL against the serial reference, zero-gradient safety and option checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "nodes/error.hpp"
#include "nodes/gaussian_density.hpp"
#include "nodes/mapping.hpp"
#include "nodes/structure.hpp"
#include "nodes/surface.hpp"
#include "nodes/two_way_gvf.hpp"
#include "opencl/context.hpp"
#include "opencl/gvf.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

const ocl::Context* opencl() {
  static std::shared_ptr<ocl::Context> ctx = ocl::Context::create("auto");
  return ctx.get();
}

// The serial reference (nullptr) and the OpenCL device, for tests that run both.
std::vector<const ocl::Context*> both_paths() { return {nullptr, opencl()}; }

// One pair on one lattice: densities and active-cell masks.
struct Pair {
  ScalarField source, target;
  std::vector<std::uint8_t> active_source, active_target;
};

// Two NMR models of the Trp-cage (1l2y: same frame, different conformations), Δ = 1 Å.
Pair trp_cage_pair(int model_s, int model_t, float spacing, float padding_voxels = 4.0f) {
  const auto models = read_structures(test::data("nmr_ensembles/1l2y.pdb"));
  DensityOptions o;
  o.spacing = spacing;
  o.padding_voxels = padding_voxels;
  const auto as = density_atoms(models.at(model_s - 1), o);
  const auto at = density_atoms(models.at(model_t - 1), o);
  const Lattice l = union_lattice(density_lattice(as, o), density_lattice(at, o));
  Pair p;
  p.source = gaussian_density(as, l, o, nullptr).field;
  p.target = gaussian_density(at, l, o, nullptr).field;
  p.active_source = active_cells(p.source, o.iso);
  p.active_target = active_cells(p.target, o.iso);
  return p;
}

// Border membership as SPEC §6 defines it, written out independently of the library.
bool border(const std::vector<std::uint8_t>& active, const Lattice& l, int i, int j, int k) {
  bool any = false;
  for (int ck = k - 1; ck <= k; ++ck)
    for (int cj = j - 1; cj <= j; ++cj)
      for (int ci = i - 1; ci <= i; ++ci)
        if (ci >= 0 && cj >= 0 && ck >= 0 && ci < l.nx - 1 && cj < l.ny - 1 && ck < l.nz - 1)
          any = any || active[l.index(ci, cj, ck)] != 0;
  return any;
}

// F~ at every node in double precision: 3 per node.
std::vector<double> expected_force(const Pair& p) {
  const Lattice& l = p.source.lattice;
  const std::vector<float> gs = p.source.packed_with_gradient(), gt = p.target.packed_with_gradient();
  std::vector<double> f(3 * l.voxels(), 0.0);
  auto unit = [](const float* g, double out[3]) {
    const double n = std::sqrt(double(g[0]) * g[0] + double(g[1]) * g[1] + double(g[2]) * g[2]);
    for (int a = 0; a < 3; ++a) out[a] = n > 0 ? g[a] / n : 0.0;
  };
  for (int k = 0; k < l.nz; ++k)
    for (int j = 0; j < l.ny; ++j)
      for (int i = 0; i < l.nx; ++i) {
        const std::size_t n = l.index(i, j, k);
        const bool bs = border(p.active_source, l, i, j, k), bt = border(p.active_target, l, i, j, k);
        double us[3] = {0, 0, 0}, ut[3] = {0, 0, 0}, r[3] = {0, 0, 0};
        if (bs) unit(&gs[4 * n + 1], us);
        if (bt) unit(&gt[4 * n + 1], ut);
        if (bs && bt) {
          const double m[3] = {us[0] + ut[0], us[1] + ut[1], us[2] + ut[2]};
          const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
          for (int a = 0; a < 3; ++a) r[a] = len > 1e-6 ? m[a] / len : 0.0;
        } else if (bs) {
          for (int a = 0; a < 3; ++a) r[a] = us[a];
        } else if (bt) {
          for (int a = 0; a < 3; ++a) r[a] = ut[a];
        }
        for (int a = 0; a < 3; ++a) f[3 * n + a] = r[a];
      }
  return f;
}

GvfField run(const Pair& p, int iterations, const ocl::Context* ctx, float tolerance = 0.0f) {
  GvfOptions o;
  o.iterations = iterations;
  o.tolerance = tolerance;
  return two_way_gvf(p.source, p.active_source, p.target, p.active_target, o, ctx);
}

// max over nodes of |v_{k+1} − (b·F~ + (1−b)(v_k + dt·Δv_k))|, the update evaluated in double.
double eq5_residual(const GvfField& vk, const GvfField& vk1, const std::vector<double>& force,
                    double dt) {
  const Lattice& l = vk.lattice;
  double worst = 0;
  for (int k = 0; k < l.nz; ++k)
    for (int j = 0; j < l.ny; ++j)
      for (int i = 0; i < l.nx; ++i) {
        const std::size_t n = l.index(i, j, k);
        const double b = vk.v[4 * n + 3];
        for (int a = 0; a < 3; ++a) {
          auto at = [&](int ii, int jj, int kk) {
            ii = std::clamp(ii, 0, l.nx - 1);
            jj = std::clamp(jj, 0, l.ny - 1);
            kk = std::clamp(kk, 0, l.nz - 1);
            return double(vk.v[4 * l.index(ii, jj, kk) + a]);
          };
          const double lap = at(i - 1, j, k) + at(i + 1, j, k) + at(i, j - 1, k) + at(i, j + 1, k) +
                             at(i, j, k - 1) + at(i, j, k + 1) - 6.0 * at(i, j, k);
          const double want = b * force[3 * n + a] + (1.0 - b) * (at(i, j, k) + dt * lap);
          worst = std::max(worst, std::fabs(double(vk1.v[4 * n + a]) - want));
        }
      }
  return worst;
}

}  // namespace

TEST(TwoWayGvf, BorderForcesAndBMatchTheirDefinition) {
  const Pair p = trp_cage_pair(1, 10, 1.0f);
  const Lattice& l = p.source.lattice;
  const std::vector<double> force = expected_force(p);
  for (const ocl::Context* ctx : both_paths()) {
    SCOPED_TRACE(ctx ? "OpenCL" : "reference");
    const GvfField f0 = run(p, 0, ctx);
    EXPECT_EQ(f0.iterations, 0);
    std::size_t bs = 0, bt = 0, both = 0, fixed = 0;
    double worst = 0;
    for (int k = 0; k < l.nz; ++k)
      for (int j = 0; j < l.ny; ++j)
        for (int i = 0; i < l.nx; ++i) {
          const std::size_t n = l.index(i, j, k);
          const bool s = border(p.active_source, l, i, j, k), t = border(p.active_target, l, i, j, k);
          bs += s;
          bt += t;
          both += s && t;
          const bool nonzero = force[3 * n] != 0 || force[3 * n + 1] != 0 || force[3 * n + 2] != 0;
          ASSERT_EQ(f0.b(i, j, k), nonzero ? 1.0f : 0.0f) << i << "," << j << "," << k;
          if (!(s || t)) {
            ASSERT_FALSE(nonzero);
          }
          fixed += nonzero;
          for (int a = 0; a < 3; ++a) worst = std::max(worst, std::fabs(f0.v[4 * n + a] - force[3 * n + a]));
        }
    EXPECT_LT(worst, 2e-6);
    EXPECT_EQ(f0.border_source, bs);
    EXPECT_EQ(f0.border_target, bt);
    EXPECT_EQ(f0.border_both, both);
    EXPECT_GT(both, 0u);
    EXPECT_GT(bs - both, 0u);  // the two models differ: some nodes border only one surface
    EXPECT_GT(bt - both, 0u);
    // After 50 iterations the border nodes still hold F~ bit for bit; b is unchanged.
    const GvfField f50 = run(p, 50, ctx);
    std::size_t changed = 0;
    for (std::size_t n = 0; n < l.voxels(); ++n) {
      if (f0.v[4 * n + 3] == 1.0f)
        for (int a = 0; a < 4; ++a) changed += f50.v[4 * n + a] != f0.v[4 * n + a];
      ASSERT_EQ(f50.v[4 * n + 3], f0.v[4 * n + 3]);
    }
    EXPECT_EQ(changed, 0u);
    std::printf("[ gvf ] %s: lattice %dx%dx%d, border S %zu, T %zu, both %zu, F~ nonzero %zu\n",
                ctx ? "OpenCL" : "reference", l.nx, l.ny, l.nz, bs, bt, both, fixed);
  }
}

TEST(TwoWayGvf, OpenClResultSatisfiesEquation5) {
  const Pair p = trp_cage_pair(1, 10, 1.0f);
  const std::vector<double> force = expected_force(p);
  for (const ocl::Context* ctx : both_paths()) {
    SCOPED_TRACE(ctx ? "OpenCL" : "reference");
    for (int k : {0, 7, 49}) {
      const GvfField a = run(p, k, ctx), b = run(p, k + 1, ctx);
      const double r = eq5_residual(a, b, force, 1.0 / 6.0);
      EXPECT_LT(r, 1e-4) << "k = " << k;
      EXPECT_LT(r, 1e-6) << "k = " << k;  // float rounding only
    }
  }
}

TEST(TwoWayGvf, OpenClAgreesWithReference) {
  const Pair p = trp_cage_pair(1, 10, 1.0f);
  const GvfField ref = run(p, 50, nullptr), cl = run(p, 50, opencl());
  ASSERT_EQ(ref.v.size(), cl.v.size());
  double worst = 0;
  for (std::size_t i = 0; i < ref.v.size(); ++i) {
    ASSERT_TRUE(std::isfinite(cl.v[i]));
    worst = std::max(worst, double(std::fabs(ref.v[i] - cl.v[i])));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_EQ(ref.iterations, 50);
  EXPECT_EQ(cl.iterations, 50);
  EXPECT_NEAR(ref.residual, cl.residual, 1e-6);
  EXPECT_GT(ref.residual, 0.0f);
  EXPECT_EQ(ref.border_source, cl.border_source);
  EXPECT_EQ(ref.border_target, cl.border_target);
  EXPECT_EQ(ref.border_both, cl.border_both);
  // Maximum principle of the stable scheme: |v| stays ≤ 1 (convex combinations of unit vectors).
  double longest = 0;
  for (std::size_t n = 0; n < ref.v.size() / 4; ++n)
    longest = std::max(longest, std::sqrt(double(cl.v[4 * n]) * cl.v[4 * n] +
                                          double(cl.v[4 * n + 1]) * cl.v[4 * n + 1] +
                                          double(cl.v[4 * n + 2]) * cl.v[4 * n + 2]));
  EXPECT_LE(longest, 1.0 + 1e-5);
  std::printf("[ gvf ] 50 iterations: residual %.3g (reference) %.3g (OpenCL), max |diff| %.2g\n",
              ref.residual, cl.residual, worst);
}

namespace {

// Each node's 6-neighbour (L1) distance in nodes to the nearest border node (b = 1), by a
// breadth-first search: after k steps v can be non-zero only within k of one.
std::vector<int> steps_from_border(const GvfField& f) {
  const Lattice& l = f.lattice;
  std::vector<int> d(l.voxels(), -1);
  std::vector<std::size_t> front;
  for (std::size_t n = 0; n < d.size(); ++n)
    if (f.v[4 * n + 3] == 1.0f) d[n] = 0, front.push_back(n);
  for (std::size_t head = 0; head < front.size(); ++head) {
    const std::size_t n = front[head];
    const int i = int(n % l.nx), j = int(n / l.nx % l.ny), k = int(n / (std::size_t(l.nx) * l.ny));
    const int next[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
    for (const auto& c : next)
      if (c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < l.nx && c[1] < l.ny && c[2] < l.nz) {
        const std::size_t m = l.index(c[0], c[1], c[2]);
        if (d[m] < 0) d[m] = d[n] + 1, front.push_back(m);
      }
  }
  return d;
}

}  // namespace

// The device skips blocks of 16 nodes that lie further from the border than the steps taken
// (kernels/gvf.cl, gvf_wake): they are zero. On lattices with wide zero margins, rows that are
// not a multiple of 16 long and rows shorter than 16, the device must still equal the serial
// reference bit for bit after 1, 2, 5 and 50 steps, and the front must be where the distance
// says: zero beyond k, non-zero somewhere at k.
TEST(TwoWayGvf, NodesBeyondTheFrontStayZeroAndTheDeviceEqualsTheReference) {
  struct Case {
    float spacing, padding_voxels;
  };
  bool short_rows = false, far_margin = false;
  for (const Case c : {Case{1.0f, 20.0f}, Case{2.0f, 9.0f}, Case{4.0f, 1.0f}}) {
    const Pair p = trp_cage_pair(1, 10, c.spacing, c.padding_voxels);
    const Lattice& l = p.source.lattice;
    SCOPED_TRACE(std::to_string(l.nx) + "x" + std::to_string(l.ny) + "x" + std::to_string(l.nz));
    short_rows = short_rows || l.nx < 16;
    const std::vector<int> d = steps_from_border(run(p, 0, nullptr));
    const std::size_t beyond5 = std::count_if(d.begin(), d.end(), [](int x) { return x > 5; });
    far_margin = far_margin || beyond5 > d.size() / 2;
    std::printf("[ gvf ] lattice %dx%dx%d: %.0f %% of the nodes more than 5 steps from the border\n", l.nx, l.ny,
                l.nz, 100.0 * double(beyond5) / double(d.size()));
    for (int k : {1, 2, 5, 50}) {
      SCOPED_TRACE("k = " + std::to_string(k));
      const GvfField ref = run(p, k, nullptr), cl = run(p, k, opencl());
      ASSERT_EQ(ref.v.size(), cl.v.size());
      EXPECT_EQ(std::memcmp(ref.v.data(), cl.v.data(), ref.v.size() * sizeof(float)), 0);
      EXPECT_EQ(ref.residual, cl.residual);
      std::size_t at_front = 0, reached = 0;
      for (std::size_t n = 0; n < d.size(); ++n) {
        const bool nonzero = ref.v[4 * n] != 0.0f || ref.v[4 * n + 1] != 0.0f || ref.v[4 * n + 2] != 0.0f;
        if (d[n] > k) {
          ASSERT_FALSE(nonzero) << "node " << n << " at distance " << d[n];
        }
        at_front += d[n] == k;
        reached += d[n] == k && nonzero;
      }
      if (at_front > 0) {
        EXPECT_GT(reached, 0u);
      }
    }
  }
  EXPECT_TRUE(short_rows);  // the cases cover rows shorter than one block
  EXPECT_TRUE(far_margin);  // and a lattice mostly more than 5 steps from the border
}

// The pair graph enqueues the GVF without a host copy (16 bytes per node not read back): the
// field is then only on the device, and the mapping walks it there to the same end points as
// with a copy, while a walk that would need the host copy is refused with a message.
TEST(TwoWayGvf, EnqueuedWithoutAHostCopyTheDeviceFieldWalksTheSame) {
  const Pair p = trp_cage_pair(1, 10, 1.0f);
  GvfOptions o;
  auto finish = [&](bool host_copy) {
    auto pending = enqueue_two_way_gvf(p.source, p.active_source, p.target, p.active_target, o, *opencl(), host_copy);
    EXPECT_EQ(clWaitForEvents(1, &pending->commands->done), CL_SUCCESS);
    return finish_two_way_gvf(*pending);
  };
  const GvfField with = finish(true), without = finish(false);
  ASSERT_EQ(with.v.size(), 4 * p.source.lattice.voxels());
  EXPECT_TRUE(without.v.empty());
  EXPECT_FALSE(without.device);  // only the walkways: nothing reads the plain field
  ASSERT_TRUE(without.walkway_source && without.walkway_target);
  EXPECT_EQ(with.residual, without.residual);
  // Each walkway is (v, ρ) of its density, bit for bit what packing the host copy gives.
  for (const bool onto_target : {true, false}) {
    const ScalarField& reach = onto_target ? p.target : p.source;
    for (const GvfField* f : {&with, &without}) {
      std::vector<float> got(4 * reach.values.size());
      opencl()->download(onto_target ? *f->walkway_target : *f->walkway_source, got);
      std::vector<float> want(got.size());
      for (std::size_t n = 0; n < reach.values.size(); ++n) {
        for (int a = 0; a < 3; ++a) want[4 * n + std::size_t(a)] = with.v[4 * n + std::size_t(a)];
        want[4 * n + 3] = reach.values[n];
      }
      EXPECT_EQ(std::memcmp(got.data(), want.data(), got.size() * sizeof(float)), 0) << onto_target;
    }
  }
  // Start points: every 7th node of the lattice (many cross the target's surface on the way).
  std::vector<Vec3> start;
  const Lattice& l = p.source.lattice;
  for (std::size_t n = 0; n < l.voxels(); n += 7)
    start.push_back(l.node(int(n % l.nx), int(n / l.nx % l.ny), int(n / (std::size_t(l.nx) * l.ny))));
  // Onto T and back toward S (the backtracking's reach): the same paths as on the host.
  for (const ScalarField* reach : {&p.target, &p.source}) {
    const VertexPaths a = deform_onto(start, with, *reach, MappingOptions{}, opencl());
    const VertexPaths b = deform_onto(start, without, *reach, MappingOptions{}, opencl());
    const VertexPaths h = deform_onto(start, with, *reach, MappingOptions{}, nullptr);
    ASSERT_EQ(a.position.size(), b.position.size());
    EXPECT_EQ(std::memcmp(a.position.data(), b.position.data(), a.position.size() * sizeof(Vec3)), 0);
    EXPECT_EQ(std::memcmp(a.g.data(), b.g.data(), a.g.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(a.position.data(), h.position.data(), a.position.size() * sizeof(Vec3)), 0);
    EXPECT_GT(a.converged.size(), 0u);
  }
  try {
    deform_onto(start, without, p.target, MappingOptions{}, nullptr);
    ADD_FAILURE() << "a walk on the host needs the host copy";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no host copy"), std::string::npos) << e.what();
  }
}

TEST(TwoWayGvf, ToleranceStopsEarlyAndTheResidualNeverGrows) {
  const Pair p = trp_cage_pair(1, 10, 1.0f);
  for (const ocl::Context* ctx : both_paths()) {
    SCOPED_TRACE(ctx ? "OpenCL" : "reference");
    const GvfField f = run(p, 5000, ctx, 1e-3f);
    EXPECT_LT(f.iterations, 5000);
    EXPECT_EQ(f.iterations % 10, 0);  // checked every check_every = 10 iterations
    EXPECT_LT(f.residual, 1e-3f);
    const GvfField before = run(p, f.iterations - 10, ctx);
    EXPECT_GE(before.residual, 1e-3f);  // it did not stop at the previous check
    float previous = 1e30f;
    for (int k = 1; k <= 40; k += 13) {
      const GvfField g = run(p, k, ctx);
      EXPECT_LE(g.residual, previous * (1 + 1e-5f) + 1e-7f) << "k = " << k;
      previous = g.residual;
    }
    std::printf("[ gvf ] %s: tolerance 1e-3 reached after %d iterations (residual %.3g)\n",
                ctx ? "OpenCL" : "reference", f.iterations, f.residual);
  }
}

TEST(TwoWayGvf, ZeroGradientsAndCancellingForcesGiveZeroNotNaN) {
  // S: a constant density (zero gradient everywhere) whose mask marks every cell active;
  // T: a real molecule. Where only S borders, F~ must be 0 (b = 0); where both do, F~ = T's.
  Pair p = trp_cage_pair(1, 1, 1.0f);
  const Lattice& l = p.source.lattice;
  ScalarField flat = p.source;
  std::fill(flat.values.begin(), flat.values.end(), 0.5f);
  std::vector<std::uint8_t> all(l.voxels(), 1);
  for (const ocl::Context* ctx : both_paths()) {
    SCOPED_TRACE(ctx ? "OpenCL" : "reference");
    GvfOptions o;
    const GvfField f = two_way_gvf(flat, all, p.target, p.active_target, o, ctx);
    const std::vector<float> gt = p.target.packed_with_gradient();
    for (int k = 0; k < l.nz; ++k)
      for (int j = 0; j < l.ny; ++j)
        for (int i = 0; i < l.nx; ++i) {
          const std::size_t n = l.index(i, j, k);
          for (int a = 0; a < 4; ++a) ASSERT_TRUE(std::isfinite(f.v[4 * n + a]));
          if (border(p.active_target, l, i, j, k)) {
            const Vec3 want = normalized(Vec3(gt[4 * n + 1], gt[4 * n + 2], gt[4 * n + 3]));
            ASSERT_NEAR(f.v[4 * n], want.x, 1e-6);
            ASSERT_EQ(f.b(i, j, k), norm(want) > 0 ? 1.0f : 0.0f);
          } else {
            ASSERT_EQ(f.b(i, j, k), 0.0f);
          }
        }
    EXPECT_EQ(f.border_source, l.voxels());
    // Opposite unit gradients on one border: F~ = 0 at every node, so the field stays 0.
    ScalarField up = p.source, down = p.source;
    for (int k = 0; k < l.nz; ++k)
      for (int j = 0; j < l.ny; ++j)
        for (int i = 0; i < l.nx; ++i) {
          const float d = 0.0625f * float(i - l.nx / 2);  // exact in float: exact negation
          up.values[l.index(i, j, k)] = 0.5f + d;
          down.values[l.index(i, j, k)] = 0.5f - d;
        }
    const auto mask = active_cells(up, 0.5f);
    const GvfField z = two_way_gvf(up, mask, down, mask, o, ctx);
    EXPECT_GT(z.border_both, 0u);
    for (float x : z.v) ASSERT_EQ(x, 0.0f);
  }
}

TEST(TwoWayGvf, SampleIsTrilinearAndClamped) {
  const Pair p = trp_cage_pair(1, 10, 1.0f);
  const GvfField f = run(p, 20, nullptr);
  const Lattice& l = f.lattice;
  const int i = l.nx / 2, j = l.ny / 2, k = l.nz / 2;
  const Vec3 a = f.at(i, j, k), b = f.at(i + 1, j, k);
  const Vec3 mid = f.sample(l.node(i, j, k) + Vec3(0.25f * l.spacing, 0, 0));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mid[c], 0.75f * a[c] + 0.25f * b[c], 1e-6);
  const Vec3 node = f.sample(l.node(i, j, k));
  EXPECT_NEAR(node.x, a.x, 1e-6);
  const Vec3 outside = f.sample(l.node(0, j, k) - Vec3(50, 0, 0));
  EXPECT_NEAR(outside.y, f.at(0, j, k).y, 1e-6);
}

TEST(TwoWayGvf, RejectsUnstableStepsAndMismatchedInputs) {
  const Pair p = trp_cage_pair(1, 10, 1.0f);
  auto with = [&](GvfOptions o) {
    return two_way_gvf(p.source, p.active_source, p.target, p.active_target, o, nullptr);
  };
  GvfOptions o;
  o.dt = 0.17f;
  try {
    with(o);
    FAIL() << "dt > 1/6 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "--gvf-dt");
  }
  o.dt = 0.0f;
  EXPECT_THROW(with(o), InputError);
  o = GvfOptions{};
  o.iterations = -1;
  EXPECT_THROW(with(o), InputError);
  o = GvfOptions{};
  o.check_every = 0;
  EXPECT_THROW(with(o), InputError);
  o = GvfOptions{};
  o.tolerance = -1;
  EXPECT_THROW(with(o), InputError);
  ScalarField shifted = p.target;
  shifted.lattice.origin.x += shifted.lattice.spacing;
  EXPECT_THROW(two_way_gvf(p.source, p.active_source, shifted, p.active_target, GvfOptions{}, nullptr),
               std::invalid_argument);  // a caller's mistake, not bad input
  std::vector<std::uint8_t> short_mask(p.active_target.begin(), p.active_target.end() - 1);
  EXPECT_THROW(two_way_gvf(p.source, p.active_source, p.target, short_mask, GvfOptions{}, nullptr),
               std::invalid_argument);
}

TEST(TwoWayGvf, Timing) {
  // CALB at Δ = 0.62 Å with a 1.15× radius copy as target: a lattice of about 100³ nodes.
  const auto calb = read_structures(test::data("calb/1tca.pdb")).at(0);
  DensityOptions o;
  o.spacing = 0.62f;
  o.padding_voxels = 4.0f;
  const auto as = density_atoms(calb, o);
  auto at = as;
  for (auto& a : at) a.sigma *= 1.15f;
  const Lattice l = union_lattice(density_lattice(as, o), density_lattice(at, o));
  Pair p;
  p.source = gaussian_density(as, l, o, nullptr).field;
  p.target = gaussian_density(at, l, o, nullptr).field;
  p.active_source = active_cells(p.source, o.iso);
  p.active_target = active_cells(p.target, o.iso);
  const double voxels = double(l.voxels());
  double ms[2] = {0, 0};
  GvfField out[2];
  for (int pass = 0; pass < 2; ++pass) {
    const ocl::Context* ctx = pass ? opencl() : nullptr;
    if (ctx) run(p, 1, ctx);  // program build outside the timing
    auto t0 = std::chrono::steady_clock::now();
    run(p, 0, ctx);
    const double setup = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    t0 = std::chrono::steady_clock::now();
    out[pass] = run(p, 50, ctx);
    ms[pass] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double per = (ms[pass] - setup) / 50;
    std::printf("[ gvf ] %s: %dx%dx%d = %.0f voxels, 50 iterations %.1f ms in all (set-up and "
                "transfers %.1f ms; %.3f ms/iteration = %.2f G voxel-updates/s, %.1f GB/s at 25 B/voxel)\n",
                pass ? "OpenCL" : "reference", l.nx, l.ny, l.nz, voxels, ms[pass], setup, per,
                voxels / (per * 1e6), voxels * 25 / (per * 1e6));
  }
  double worst = 0;
  for (std::size_t i = 0; i < out[0].v.size(); ++i)
    worst = std::max(worst, double(std::fabs(out[0].v[i] - out[1].v[i])));
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(voxels, 8e5);
}
