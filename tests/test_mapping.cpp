// Mapping deformation (SPEC §7, §13): concentric Gaussian spheres with a known answer,
// identical inputs, backtracking, zero fields, OpenCL against the reference, real proteins.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <memory>
#include <string>

#include "nodes/error.hpp"
#include "nodes/gaussian_density.hpp"
#include "nodes/mapping.hpp"
#include "nodes/marching_tetrahedra.hpp"
#include "nodes/regularisation.hpp"
#include "nodes/structure.hpp"
#include "nodes/surface.hpp"
#include "nodes/two_way_gvf.hpp"
#include "opencl/context.hpp"
#include "opencl/mapping.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

const ocl::Context* opencl() {
  static std::shared_ptr<ocl::Context> ctx = ocl::Context::create("auto");
  return ctx.get();
}

// The serial reference (nullptr) and the OpenCL device, for tests that run both.
std::vector<const ocl::Context*> both_paths() { return {nullptr, opencl()}; }

const double kLn2 = std::log(2.0);

// One atom's density ρ(x) = exp(−|x − c|² / (2σ²)) with σ chosen so that ρ = 0.5 on |x − c| = radius.
ScalarField gaussian_sphere(const Lattice& l, const Vec3& c, double radius) {
  const double sigma = radius / std::sqrt(2.0 * kLn2);
  ScalarField f;
  f.lattice = l;
  f.values.resize(l.voxels());
  for (int k = 0; k < l.nz; ++k)
    for (int j = 0; j < l.ny; ++j)
      for (int i = 0; i < l.nx; ++i) {
        const Vec3 p = l.node(i, j, k);
        const double dx = p.x - c.x, dy = p.y - c.y, dz = p.z - c.z;
        f.values[l.index(i, j, k)] = float(std::exp(-(dx * dx + dy * dy + dz * dz) / (2 * sigma * sigma)));
      }
  return f;
}

// Radius at which the trilinear density crosses iso along the ray c + t·d (bisection).
double level_radius(const ScalarField& f, const Vec3& c, const Vec3& d, double lo, double hi) {
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (f.sample(c + d * float(mid)) > 0.5f ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<Vec3> fibonacci_directions(int n) {
  std::vector<Vec3> d;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, rho = std::sqrt(1.0 - z * z);
    d.emplace_back(float(rho * std::cos(golden * i)), float(rho * std::sin(golden * i)), float(z));
  }
  return d;
}

struct Spheres {
  Vec3 centre{0.31f, -0.17f, 0.23f};  // off the lattice nodes on purpose
  double r = 0, R = 0;
  ScalarField source, target;
  std::vector<std::uint8_t> active_source, active_target;
  GvfField field;
  std::vector<Vec3> directions, start;  // start: on the source's trilinear level set
};

Spheres spheres(double r, double R, float spacing) {
  Spheres s;
  s.r = r;
  s.R = R;
  const float pad = float(std::max(r, R)) + 5.0f;
  const Lattice l = Lattice::covering(s.centre - Vec3(pad, pad, pad), s.centre + Vec3(pad, pad, pad), spacing, 0.0f);
  s.source = gaussian_sphere(l, s.centre, r);
  s.target = gaussian_sphere(l, s.centre, R);
  s.active_source = active_cells(s.source, 0.5f);
  s.active_target = active_cells(s.target, 0.5f);
  s.field = two_way_gvf(s.source, s.active_source, s.target, s.active_target, GvfOptions{}, nullptr);
  s.directions = fibonacci_directions(400);
  for (const Vec3& d : s.directions)
    s.start.push_back(s.centre + d * float(level_radius(s.source, s.centre, d, 0.3 * r, 2.0 * r)));
  return s;
}

struct Errors {
  double end = 0;         // worst |distance of an end point to reach's trilinear level set|, Å
  double g = 0, g_mean = 0;  // worst and mean |g − |R − r||, Å
  double g_discrete = 0;  // worst |g − distance between the two trilinear level sets|, Å
  double g_min = 1e30;
  double level = 0;       // worst |trilinear level-set radius − analytic radius| of the two spheres
};

// End points against reach's trilinear level set along the ray from the centre; g against
// the analytic |R − r| and against the distance between the two discrete level sets.
Errors measure(const Spheres& s, const VertexPaths& p, const ScalarField& reach, double reach_radius,
               const ScalarField& from, double from_radius, const std::vector<Vec3>& start) {
  Errors e;
  for (std::size_t v = 0; v < p.position.size(); ++v) {
    const Vec3 off = p.position[v] - s.centre;
    const Vec3 dir = off / norm(off);
    const double level = level_radius(reach, s.centre, dir, 0.3 * reach_radius, 2.0 * reach_radius);
    e.end = std::max(e.end, std::fabs(double(norm(off)) - level));
    const double dg = std::fabs(p.g[v] - std::fabs(s.R - s.r));
    e.g = std::max(e.g, dg);
    e.g_mean += dg / double(p.position.size());
    const Vec3 sdir = normalized(start[v] - s.centre);
    const double from_level = level_radius(from, s.centre, sdir, 0.3 * from_radius, 2.0 * from_radius);
    const double discrete = std::fabs(level - from_level);
    e.level = std::max({e.level, std::fabs(level - reach_radius), std::fabs(from_level - from_radius)});
    e.g_discrete = std::max(e.g_discrete, std::fabs(p.g[v] - discrete));
    e.g_min = std::min(e.g_min, double(p.g[v]));
  }
  return e;
}

void expect_same(const VertexPaths& a, const VertexPaths& b, float spacing) {
  ASSERT_EQ(a.position.size(), b.position.size());
  double dp = 0, dg = 0;
  std::size_t step_mismatch = 0;
  for (std::size_t v = 0; v < a.position.size(); ++v) {
    dp = std::max(dp, double(norm(a.position[v] - b.position[v])));
    dg = std::max(dg, double(std::fabs(a.g[v] - b.g[v])));
    step_mismatch += a.steps[v] != b.steps[v];
    EXPECT_EQ(a.converged[v], b.converged[v]) << "vertex " << v;
  }
  EXPECT_LE(dp, 1e-3 * spacing);
  EXPECT_LE(dg, 1e-3 * spacing);
  EXPECT_EQ(step_mismatch, 0u);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.stalled, b.stalled);
}

}  // namespace

class SphereMapping : public ::testing::TestWithParam<std::tuple<float, double, double>> {};

TEST_P(SphereMapping, EndsOnTargetWithNetLengthRMinusR) {
  const auto [spacing, r, R] = GetParam();
  const Spheres s = spheres(r, R, spacing);
  const VertexPaths ref = deform_onto(s.start, s.field, s.target, MappingOptions{}, nullptr);
  const VertexPaths cl = deform_onto(s.start, s.field, s.target, MappingOptions{}, opencl());
  for (const VertexPaths* p : {&ref, &cl}) {
    SCOPED_TRACE(p == &ref ? "reference" : "OpenCL");
    std::size_t converged = 0;
    for (auto c : p->converged) converged += c;
    EXPECT_EQ(converged, s.start.size());
    const Errors e = measure(s, *p, s.target, R, s.source, r, s.start);
    EXPECT_LE(e.end, 0.05 * spacing);
    EXPECT_LE(e.end, 0.0125 * spacing + 1e-5);  // within the last step (0.1Δ halved 3 times)
    // g against the gap between the two discrete (trilinear) level sets along the path: the
    // mapping's own error, bounded by the last step.
    EXPECT_LE(e.g_discrete, 0.02 * spacing);
    // g against the analytic |R − r|: this also holds the trilinear level sets' own deviation
    // from the analytic spheres (up to 0.125 Å at Δ = 1, 0.027 Å at Δ = 0.5), which brings the
    // worst vertex at Δ = 1 to 0.1000 Å; 1e-4 Å covers float rounding of that worst case.
    EXPECT_LE(e.g, 0.1 * spacing + 1e-4);
    EXPECT_LE(e.g_mean, 0.03 * spacing);
    EXPECT_GT(e.g_min, 0.0);  // net length is positive, whichever sphere is larger
    std::printf("[ map ] %s Δ=%.2f r=%.1f→R=%.1f: %d iterations, max end-to-level-set %.4f Å, "
                "|g−|R−r|| max %.5f mean %.4f Å, |g − discrete gap| max %.4f Å (level sets "
                "off the analytic spheres by up to %.4f Å)\n",
                p == &ref ? "reference" : "OpenCL   ", spacing, r, R, p->iterations, e.end, e.g,
                e.g_mean, e.g_discrete, e.level);
  }
  expect_same(ref, cl, spacing);
}

INSTANTIATE_TEST_SUITE_P(Spheres, SphereMapping,
                         ::testing::Values(std::make_tuple(1.0f, 2.0, 2.5), std::make_tuple(1.0f, 2.5, 2.0),
                                           std::make_tuple(0.5f, 2.0, 2.5), std::make_tuple(0.5f, 2.5, 2.0)));

TEST(Mapping, BacktrackingReturnsToTheSourceSphere) {
  for (float spacing : {1.0f, 0.5f}) {
    const Spheres s = spheres(2.0, 2.5, spacing);
    const VertexPaths forward = deform_onto(s.start, s.field, s.target, MappingOptions{}, nullptr);
    for (const ocl::Context* ctx : both_paths()) {
      SCOPED_TRACE(ctx ? "OpenCL" : "reference");
      const VertexPaths back = deform_onto(forward.position, s.field, s.source, MappingOptions{}, ctx);
      const Errors e = measure(s, back, s.source, s.r, s.target, s.R, forward.position);
      std::size_t converged = 0;
      double home = 0;
      for (std::size_t v = 0; v < back.position.size(); ++v) {
        converged += back.converged[v];
        home = std::max(home, double(norm(back.position[v] - s.start[v])));
      }
      EXPECT_EQ(converged, s.start.size());
      EXPECT_LE(e.end, 0.05 * spacing);
      EXPECT_LE(e.g, 0.1 * spacing);
      EXPECT_GT(e.g_min, 0.0);
      EXPECT_LE(home, 0.1 * spacing);  // the same streamline back to where it started
      std::printf("[ back ] %s Δ=%.2f: max end-to-S %.4f Å, |g−|R−r|| max %.4f Å, max distance "
                  "to original start %.4f Å\n",
                  ctx ? "OpenCL   " : "reference", spacing, e.end, e.g, home);
    }
  }
}

TEST(Mapping, IdenticalSurfacesMoveNothing) {
  for (float spacing : {1.0f, 0.5f}) {
    Spheres s = spheres(2.0, 2.0, spacing);
    for (const ocl::Context* ctx : both_paths()) {
      SCOPED_TRACE(ctx ? "OpenCL" : "reference");
      const VertexPaths p = deform_onto(s.start, s.field, s.target, MappingOptions{}, ctx);
      EXPECT_EQ(p.iterations, 0);
      for (std::size_t v = 0; v < s.start.size(); ++v) {
        ASSERT_EQ(p.position[v], s.start[v]);
        ASSERT_EQ(p.g[v], 0.0f);
        ASSERT_EQ(p.converged[v], 1);
      }
    }
  }
}

TEST(Mapping, ZeroFieldStopsWithoutNaN) {
  const Spheres s = spheres(2.0, 2.5, 1.0f);
  GvfField zero = s.field;
  std::fill(zero.v.begin(), zero.v.end(), 0.0f);
  for (const ocl::Context* ctx : both_paths()) {
    SCOPED_TRACE(ctx ? "OpenCL" : "reference");
    const VertexPaths p = deform_onto(s.start, zero, s.target, MappingOptions{}, ctx);
    EXPECT_EQ(p.stalled, s.start.size());
    EXPECT_EQ(p.unconverged, s.start.size());
    for (std::size_t v = 0; v < s.start.size(); ++v) {
      ASSERT_EQ(p.position[v], s.start[v]);
      ASSERT_EQ(p.g[v], 0.0f);
      ASSERT_EQ(p.converged[v], 0);
    }
    // A far point in the real field, where v has not diffused to: stalled too, still finite.
    const VertexPaths far = deform_onto({s.centre + Vec3(7.0f, 7.0f, 7.0f)}, s.field, s.target,
                                        MappingOptions{}, ctx);
    EXPECT_TRUE(std::isfinite(far.position[0].x) && std::isfinite(far.g[0]));
  }
}

TEST(Mapping, MaxIterationsLeavesVerticesUnconverged) {
  const Spheres s = spheres(2.0, 2.5, 0.5f);
  MappingOptions o;
  o.max_iterations = 3;
  o.check_every = 2;  // launches of 2 + 1 steps
  const VertexPaths ref = deform_onto(s.start, s.field, s.target, o, nullptr);
  const VertexPaths cl = deform_onto(s.start, s.field, s.target, o, opencl());
  EXPECT_EQ(ref.iterations, 3);
  EXPECT_EQ(ref.unconverged, s.start.size());  // 0.5 Å needs 10 steps of 0.05 Å
  for (std::size_t v = 0; v < s.start.size(); ++v) EXPECT_NEAR(ref.g[v], 3 * 0.05f, 1e-5);
  expect_same(ref, cl, 0.5f);
}

TEST(Mapping, LaunchChunkingDoesNotChangeTheWalk) {
  // The kernels keep the whole walk state in buffers: any number of steps per launch gives
  // bit-identical paths.
  const Spheres s = spheres(2.5, 2.0, 0.5f);
  MappingOptions o;
  o.check_every = 16;
  const VertexPaths base = deform_onto(s.start, s.field, s.target, o, opencl());
  for (int every : {1, 3, 1000}) {
    o.check_every = every;
    const VertexPaths p = deform_onto(s.start, s.field, s.target, o, opencl());
    for (std::size_t v = 0; v < s.start.size(); ++v) {
      ASSERT_EQ(p.position[v], base.position[v]) << "check_every " << every;
      ASSERT_EQ(p.g[v], base.g[v]);
      ASSERT_EQ(p.steps[v], base.steps[v]);
    }
  }
}

TEST(Mapping, LeavingTheLatticeStopsTheWalk) {
  // A uniform field along +x and a reach density below iso everywhere: the point walks +x in
  // steps of 0.1·Δ until it steps out of the lattice, and stops there, unconverged.
  const Spheres s = spheres(2.0, 2.5, 1.0f);
  GvfField uniform = s.field;
  for (std::size_t n = 0; n < uniform.v.size() / 4; ++n) {
    uniform.v[4 * n + 0] = 1.0f;
    uniform.v[4 * n + 1] = uniform.v[4 * n + 2] = uniform.v[4 * n + 3] = 0.0f;
  }
  ScalarField empty = s.target;
  std::fill(empty.values.begin(), empty.values.end(), 0.0f);
  const Lattice& l = empty.lattice;
  const Vec3 start = l.node(l.nx - 3, l.ny / 2, l.nz / 2);  // 2 Å from the +x face
  for (const ocl::Context* ctx : both_paths()) {
    SCOPED_TRACE(ctx ? "OpenCL" : "reference");
    const VertexPaths p = deform_onto({start}, uniform, empty, MappingOptions{}, ctx);
    EXPECT_EQ(p.end[0], PathEnd::left_lattice);
    EXPECT_EQ(p.left_lattice, 1u);
    EXPECT_EQ(p.converged[0], 0);
    EXPECT_NEAR(p.steps[0], 21, 1);  // 2 Å / 0.1 Å, then one step out
    EXPECT_NEAR(p.g[0], 0.1f * p.steps[0], 1e-4);
    EXPECT_GT(l.to_lattice(p.position[0]).x, float(l.nx - 1));
    EXPECT_LT(l.to_lattice(p.position[0]).x, float(l.nx - 1) + 0.11f);
  }
}

TEST(Mapping, RejectsBadOptionsAndInputs) {
  const Spheres s = spheres(2.0, 2.5, 1.0f);
  auto with = [&](MappingOptions o) { return deform_onto(s.start, s.field, s.target, o, nullptr); };
  MappingOptions o;
  o.initial_step = 0;
  try {
    with(o);
    FAIL() << "zero step accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "--map-step");
  }
  o = MappingOptions{};
  o.freeze_step = 0.2f;  // above the initial step
  EXPECT_THROW(with(o), InputError);
  o = MappingOptions{};
  o.max_iterations = -1;
  EXPECT_THROW(with(o), InputError);
  o = MappingOptions{};
  o.check_every = 0;
  EXPECT_THROW(with(o), InputError);
  ScalarField other = s.target;
  other.lattice.spacing = 0.9f;
  EXPECT_THROW(deform_onto(s.start, s.field, other, MappingOptions{}, nullptr), std::invalid_argument);
  EXPECT_THROW(deform_onto({Vec3(NAN, 0, 0)}, s.field, s.target, MappingOptions{}, nullptr), std::invalid_argument);
}

namespace {

struct ProteinPair {
  ScalarField source, target;
  Surface surface_source;
  std::vector<std::uint8_t> active_target;
  GvfField field;
};

ProteinPair protein_pair(const std::vector<DensityAtom>& as, const std::vector<DensityAtom>& at,
                         float spacing, const ocl::Context* gvf_ctx) {
  DensityOptions o;
  o.spacing = spacing;
  o.padding_voxels = 4.0f;
  const Lattice l = union_lattice(density_lattice(as, o), density_lattice(at, o));
  ProteinPair p;
  p.source = gaussian_density(as, l, o, nullptr).field;
  p.target = gaussian_density(at, l, o, nullptr).field;
  p.surface_source = marching_tetrahedra(p.source);
  p.active_target = active_cells(p.target, o.iso);
  p.field = two_way_gvf(p.source, p.surface_source.active, p.target, p.active_target, GvfOptions{}, gvf_ctx);
  return p;
}

std::vector<DensityAtom> trp_cage(int model) {
  DensityOptions o;
  return density_atoms(read_structures(test::data("nmr_ensembles/1l2y.pdb")).at(model - 1), o);
}

// First-order distance |ρ − iso| / |∇ρ| of p to a density's level set, Å.
double level_distance(const ScalarField& f, const Vec3& p) {
  const float gn = norm(f.gradient(p));
  return gn > 0 ? std::fabs(f.sample(p) - 0.5f) / gn : 1e30;
}

}  // namespace

TEST(Mapping, RealProteinPairConvergesOntoTheTarget) {
  const ProteinPair p = protein_pair(trp_cage(1), trp_cage(10), 1.0f, nullptr);
  const std::vector<Vec3>& start = p.surface_source.mesh.positions;
  ASSERT_GT(start.size(), 500u);
  const VertexPaths ref = deform_onto(start, p.field, p.target, MappingOptions{}, nullptr);
  const VertexPaths cl = deform_onto(start, p.field, p.target, MappingOptions{}, opencl());
  expect_same(ref, cl, 1.0f);
  std::size_t converged = 0;
  double worst = 0, g_max = 0;
  for (std::size_t v = 0; v < start.size(); ++v) {
    ASSERT_TRUE(std::isfinite(cl.position[v].x) && std::isfinite(cl.g[v]));
    if (!ref.converged[v]) continue;
    ++converged;
    // Frozen right after a crossing step of < 0.02·Δ: the level set lies within that step.
    worst = std::max(worst, level_distance(p.target, ref.position[v]));
    g_max = std::max(g_max, double(ref.g[v]));
  }
  EXPECT_LE(worst, 0.02);
  EXPECT_GT(double(converged), 0.95 * double(start.size()));
  std::printf("[ map ] 1l2y model 1 → 10 at Δ=1: %zu vertices, %zu converged, %zu stalled, "
              "%d iterations (slowest), max end-to-level-set %.4f Å, max g %.2f Å\n",
              start.size(), converged, ref.stalled, ref.iterations, worst, g_max);
}

// Both step kernels on this device: map_steps (one vertex per work-item, what a GPU runs) and
// map_steps_x2 (two, what a CPU runs), on a real pair with an odd vertex count (the last
// work-item of map_steps_x2 holds one): the same end state bit for bit, and the serial walk's.
TEST(Mapping, BothStepKernelsGiveTheSameWalkBitForBit) {
  const ProteinPair p = protein_pair(trp_cage(1), trp_cage(10), 1.0f, nullptr);
  std::vector<Vec3> start = p.surface_source.mesh.positions;
  if (start.size() % 2 == 0) start.pop_back();
  ASSERT_GT(start.size(), 500u);
  DeviceWalk w = device_walk(start, p.field, p.target, MappingOptions{});
  const ocl::Buffer walkway = device_walkway(*opencl(), p.field, p.target);
  w.schedule.vertices_per_item = 1;
  const ocl::MapRun one = ocl::deform_on_device(*opencl(), w.grid, walkway, w.xyz, w.schedule);
  w.schedule.vertices_per_item = 2;
  const ocl::MapRun two = ocl::deform_on_device(*opencl(), w.grid, walkway, w.xyz, w.schedule);
  EXPECT_EQ(one.pos_g, two.pos_g);
  EXPECT_EQ(one.status, two.status);
  EXPECT_EQ(one.steps, two.steps);
  EXPECT_EQ(one.crossings, two.crossings);
  EXPECT_EQ(one.launches, two.launches);
  const VertexPaths ref = deform_onto(start, p.field, p.target, MappingOptions{}, nullptr);
  expect_same(ref, paths_from_run(start, one), 1.0f);
  int most = 0;
  for (int s : one.steps) most = std::max(most, s);
  EXPECT_GT(most, 16) << "the walk should span more than one launch";
  w.schedule.vertices_per_item = 3;
  EXPECT_THROW(ocl::deform_on_device(*opencl(), w.grid, walkway, w.xyz, w.schedule), std::invalid_argument);
}

// MappingOptions::reach_max lets map_init skip the gradient where √3·reach_max/Δ already
// rules out a start freeze: on the source's vertices (most far from T's level set) and on
// the target's own (most frozen at the start) the walk is the same bit for bit with the
// bound as without, and the serial walk's. density_bound: the maximum, or no bound.
TEST(Mapping, TheDensityBoundLeavesTheWalkUnchanged) {
  const ProteinPair p = protein_pair(trp_cage(1), trp_cage(10), 1.0f, nullptr);
  std::vector<Vec3> start = p.surface_source.mesh.positions;
  Mesh target_mesh = marching_tetrahedra(p.target).mesh;
  regularise(target_mesh, p.target, RegularisationOptions{}, nullptr);
  start.insert(start.end(), target_mesh.positions.begin(), target_mesh.positions.end());
  MappingOptions bounded;
  bounded.reach_max = density_bound(p.target.values);
  ASSERT_EQ(bounded.reach_max, *std::max_element(p.target.values.begin(), p.target.values.end()));
  const VertexPaths plain = deform_onto(start, p.field, p.target, MappingOptions{}, opencl());
  const VertexPaths with_bound = deform_onto(start, p.field, p.target, bounded, opencl());
  EXPECT_EQ(plain.position, with_bound.position);
  EXPECT_EQ(plain.g, with_bound.g);
  EXPECT_EQ(plain.steps, with_bound.steps);
  EXPECT_EQ(plain.converged, with_bound.converged);
  expect_same(deform_onto(start, p.field, p.target, bounded, nullptr), with_bound, 1.0f);
  // Both kinds of start are there: frozen at once, and ruled out by the bound.
  const float spacing = p.target.lattice.spacing, freeze = MappingOptions{}.freeze_step * spacing;
  const float bound = 1.01f * std::sqrt(3.0f) * bounded.reach_max / spacing;
  std::size_t frozen_at_start = 0, ruled_out = 0;
  for (std::size_t v = 0; v < start.size(); ++v) {
    frozen_at_start += with_bound.steps[v] == 0 && with_bound.converged[v];
    ruled_out += !(std::fabs(p.target.sample(start[v]) - 0.5f) < freeze * bound);
  }
  EXPECT_GT(frozen_at_start, start.size() / 4);
  EXPECT_GT(ruled_out, start.size() / 4);
  EXPECT_EQ(density_bound({0.0f, 2.5f, 1.0f}), 2.5f);
  EXPECT_TRUE(std::isinf(density_bound({0.5f, -1e-9f})));
  EXPECT_TRUE(std::isinf(density_bound({0.5f, -0.0f})));
  EXPECT_TRUE(std::isinf(density_bound({0.5f, std::numeric_limits<float>::infinity()})));
  EXPECT_TRUE(std::isinf(density_bound({0.5f, std::nanf("")})));
  std::printf("[ map ] 1l2y 1 -> 10 and onto its own vertices: %zu starts, %zu frozen at the start, %zu ruled "
              "out by the density bound %.3f\n", start.size(), frozen_at_start, ruled_out, double(bounded.reach_max));
  bounded.reach_max = -1.0f;
  EXPECT_THROW(bounded.validate(), InputError);
}

TEST(Mapping, RealProteinOntoItselfOnlyClosesTheGapToTheLevelSet) {
  // Identical S and T. Marching-tetrahedra vertices on face and body diagonals lie only near
  // the trilinear level set (up to ≈0.17·Δ off): those walk that distance and freeze; every
  // vertex within the freeze bound stays exactly where it is. After regularisation (which
  // projects onto the level set) nearly all of them stay.
  const auto atoms = trp_cage(1);
  const ProteinPair p = protein_pair(atoms, atoms, 1.0f, nullptr);
  Mesh regularised = p.surface_source.mesh;
  regularise(regularised, p.source, RegularisationOptions{}, nullptr);
  for (const Mesh* mesh : {&p.surface_source.mesh, static_cast<const Mesh*>(&regularised)}) {
    const bool raw = mesh == &p.surface_source.mesh;
    SCOPED_TRACE(raw ? "marching tetrahedra" : "regularised");
    const std::vector<Vec3>& start = mesh->positions;
    const VertexPaths cl = deform_onto(start, p.field, p.target, MappingOptions{}, opencl());
    std::size_t still = 0, converged = 0;
    double moved = 0, gap = 0;
    for (std::size_t v = 0; v < start.size(); ++v) {
      const double d0 = level_distance(p.target, start[v]);
      converged += cl.converged[v];
      moved = std::max(moved, double(norm(cl.position[v] - start[v])));
      if (d0 < 0.01) {
        ++still;
        ASSERT_EQ(cl.position[v], start[v]);
        ASSERT_EQ(cl.g[v], 0.0f);
        ASSERT_EQ(cl.steps[v], 0);
      } else if (cl.converged[v]) {
        gap = std::max(gap, std::fabs(cl.g[v] - d0));
        // A path cannot be shorter than the distance it closes (less the last step); it
        // follows the field rather than the normal, so it may be somewhat longer.
        EXPECT_GE(cl.g[v], 0.8 * d0 - 0.02);  // d0 is first-order: it overestimates a little
        EXPECT_LE(cl.g[v], 2.0 * d0 + 0.02);
        EXPECT_LE(level_distance(p.target, cl.position[v]), 0.02);
      }
    }
    EXPECT_EQ(converged, start.size());
    if (!raw) {
      EXPECT_GT(double(still), 0.99 * double(start.size()));
    }
    std::printf("[ map ] 1l2y onto itself (%s): %zu of %zu vertices frozen at the start, max move "
                "%.4f Å, max |g − first-order distance| %.4f Å\n",
                raw ? "marching tetrahedra" : "regularised", still, start.size(), moved, gap);
  }
}

TEST(Mapping, DisjointSurfacesAreTrappedNotMapped) {
  // T far beside S: S's points fall into S's own centre (a sink of the field away from T's
  // isosurface) and stop there, trapped or stalled, long before max_iterations.
  Spheres s;
  const Vec3 c_t = s.centre + Vec3(9.0f, 0, 0);
  const Lattice l = Lattice::covering(s.centre - Vec3(7, 7, 7), c_t + Vec3(7, 7, 7), 1.0f, 0.0f);
  s.source = gaussian_sphere(l, s.centre, 2.0);
  s.target = gaussian_sphere(l, c_t, 2.0);
  const GvfField field = two_way_gvf(s.source, active_cells(s.source, 0.5f), s.target,
                                     active_cells(s.target, 0.5f), GvfOptions{}, nullptr);
  std::vector<Vec3> start;
  for (const Vec3& d : fibonacci_directions(200))
    start.push_back(s.centre + d * float(level_radius(s.source, s.centre, d, 0.6, 4.0)));
  for (const ocl::Context* ctx : both_paths()) {
    SCOPED_TRACE(ctx ? "OpenCL" : "reference");
    const VertexPaths p = deform_onto(start, field, s.target, MappingOptions{}, ctx);
    EXPECT_EQ(p.unconverged, start.size());
    EXPECT_EQ(p.trapped + p.stalled, start.size());
    EXPECT_GT(p.trapped, 0u);
    EXPECT_LT(p.iterations, 100);
    for (std::size_t v = 0; v < start.size(); ++v) {
      ASSERT_TRUE(std::isfinite(p.position[v].x) && std::isfinite(p.g[v]));
      EXPECT_LT(norm(p.position[v] - s.centre), 0.5f);  // stopped at S's centre
    }
  }
}

TEST(Mapping, Timing) {
  // CALB at Δ = 0.62 Å onto a copy with 1.15× radii: about 100³ nodes; ≈50k of its vertices.
  const auto calb = read_structures(test::data("calb/1tca.pdb")).at(0);
  DensityOptions o;
  const auto as = density_atoms(calb, o);
  auto at = as;
  for (auto& a : at) a.sigma *= 1.15f;
  const ProteinPair p = protein_pair(as, at, 0.62f, opencl());
  const std::vector<Vec3>& mesh = p.surface_source.mesh.positions;
  std::vector<Vec3> start;  // 50k vertices spread over the whole surface
  const std::size_t count = std::min<std::size_t>(50000, mesh.size());
  for (std::size_t v = 0; v < count; ++v) start.push_back(mesh[v * mesh.size() / count]);
  const Lattice& l = p.source.lattice;
  VertexPaths out[2];
  for (int pass = 0; pass < 2; ++pass) {
    const ocl::Context* ctx = pass ? opencl() : nullptr;
    if (ctx) deform_onto({start[0]}, p.field, p.target, MappingOptions{}, ctx);  // program build
    const auto t0 = std::chrono::steady_clock::now();
    out[pass] = deform_onto(start, p.field, p.target, MappingOptions{}, ctx);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::size_t converged = 0;
    double steps = 0;
    for (std::size_t v = 0; v < start.size(); ++v) {
      converged += out[pass].converged[v];
      steps += out[pass].steps[v];
    }
    std::printf("[ map ] %s: lattice %dx%dx%d, %zu vertices, %zu converged, %d iterations (slowest), "
                "%.1f steps mean, %.1f ms (%.1f M vertex-steps/s)\n",
                pass ? "OpenCL   " : "reference", l.nx, l.ny, l.nz, start.size(), converged,
                out[pass].iterations, steps / start.size(), ms, steps / (ms * 1e3));
  }
  expect_same(out[0], out[1], 0.62f);
  EXPECT_EQ(start.size(), 50000u);
  EXPECT_GT(l.voxels(), 800000u);
}

