// Regularisation: vertices end on the level set, triangles get better, OpenCL = serial reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "nodes/gaussian_density.hpp"
#include "nodes/marching_tetrahedra.hpp"
#include "nodes/regularisation.hpp"
#include "nodes/structure.hpp"
#include "opencl/context.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {
std::shared_ptr<ocl::Context> context() {
  static auto ctx = ocl::Context::create("auto");
  return ctx;
}

struct Quality {
  float mean_min_angle, fraction_below_15;
};
Quality quality(const Mesh& m) {
  const std::vector<float> a = min_angles(m);
  const float mean = std::accumulate(a.begin(), a.end(), 0.0f) / float(a.size());
  const float below = float(std::count_if(a.begin(), a.end(), [](float x) { return x < 15.0f; })) / float(a.size());
  return {mean, below};
}

struct Fixture {
  Density density;
  Surface surface;
};
Fixture calb(float spacing) {
  const auto members = read_structures(test::data("calb/1tca.pdb"));
  DensityOptions o;
  o.spacing = spacing;
  const auto atoms = density_atoms(members.at(0), o);
  Fixture f{gaussian_density(atoms, density_lattice(atoms, o), o, context().get()), {}};
  f.surface = marching_tetrahedra(f.density.field, {o.iso});
  return f;
}
}  // namespace

// Fraction of vertices whose first-order distance to the level set is within tol.
float fraction_within(const Mesh& m, const ScalarField& density, float tol) {
  const std::vector<float> packed = density.packed_with_gradient();
  std::size_t ok = 0;
  for (const Vec3& p : m.positions) {
    float s[4];
    sample_packed(packed, density.lattice, p, s);
    const float g = std::sqrt(s[1] * s[1] + s[2] * s[2] + s[3] * s[3]);
    ok += g > 0 && std::fabs(s[0] - 0.5f) / g <= tol;
  }
  return float(ok) / float(m.positions.size());
}

TEST(Regularisation, StaysOnTheLevelSetAndImprovesTriangles) {
  for (float spacing : {2.0f, 1.5f, 1.0f}) {
    Fixture f = calb(spacing);
    Mesh mesh = f.surface.mesh;
    const Quality before = quality(mesh);
    const RegularisationReport r = regularise(mesh, f.density.field, {}, context().get());
    const Quality after = quality(mesh);
    std::printf("1tca @%.1f A: %d iterations, %zu/%zu frozen; max |rho-iso|/|grad| %.4f -> %.4f A "
                "(%.4f spacing); mean min angle %.2f -> %.2f deg; below 15 deg %.3f -> %.3f\n",
                spacing, r.iterations, r.frozen, mesh.positions.size(), r.max_distance_before,
                r.max_distance, r.max_distance / spacing, before.mean_min_angle,
                after.mean_min_angle, before.fraction_below_15, after.fraction_below_15);
    const float within = fraction_within(mesh, f.density.field, 0.05f * spacing);
    std::printf("  fraction of vertices within 0.05 spacing of the level set: %.5f\n", within);
    if (spacing <= 1.5f) {
      EXPECT_LE(r.max_distance, 0.05f * spacing);
    } else {
      // At 2 Å a handful of vertices sit in micro-cavities that the tetrahedral interpolant of
      // marching tetrahedra has and the trilinear one does not: no level set is near them.
      EXPECT_GE(within, 0.999f);
    }
    EXPECT_FLOAT_EQ(max_level_set_distance(mesh, f.density.field, 0.5f), r.max_distance);
    EXPECT_GT(after.mean_min_angle, before.mean_min_angle + 1.0f);
    EXPECT_LT(after.fraction_below_15, before.fraction_below_15);
    // The mesh keeps its topology and stays closed.
    EXPECT_TRUE(mesh_topology(mesh).closed_manifold());
  }
}

TEST(Regularisation, OpenCLAgreesWithTheSerialReference) {
  Fixture f = calb(2.0f);
  Mesh on_device = f.surface.mesh, on_host = f.surface.mesh;
  const RegularisationReport a = regularise(on_device, f.density.field, {}, context().get());
  const RegularisationReport b = regularise(on_host, f.density.field, {}, nullptr);
  EXPECT_EQ(a.iterations, b.iterations);
  float worst = 0;
  for (std::size_t v = 0; v < on_host.positions.size(); ++v)
    worst = std::max(worst, norm(on_device.positions[v] - on_host.positions[v]));
  std::printf("max |OpenCL - serial| after %d iterations: %.2e A\n", a.iterations, worst);
  EXPECT_LT(worst, 1e-3f * 2.0f);
  EXPECT_NEAR(a.max_distance, b.max_distance, 1e-4f);
}

TEST(Regularisation, PureSmoothingWithoutTheExternalForceLeavesTheLevelSet) {
  // MegaMol's ensemble code used μ = 0; the tangential projection alone is what keeps our
  // internal force from shrinking the mesh, and μ > 0 is what corrects the drift.
  Fixture f = calb(2.0f);
  Mesh with = f.surface.mesh, without = f.surface.mesh;
  RegularisationOptions o;
  o.iterations = 30;
  const RegularisationReport a = regularise(with, f.density.field, o, context().get());
  o.external_weight = 0.0f;
  const RegularisationReport b = regularise(without, f.density.field, o, context().get());
  EXPECT_LT(a.max_distance, b.max_distance);
}

// Where ρ has no gradient, a vertex's normal is its faces' (area-weighted); elsewhere −∇ρ/|∇ρ|.
// A density that is flat in one half of the box puts half the vertices of a mesh there.
TEST(Regularisation, NormalsAreTheFacesWhereTheDensityIsFlatAndTheGradientsElsewhere) {
  Fixture f = calb(2.0f);
  ScalarField half = f.density.field;
  const Lattice& l = half.lattice;
  const int flat_from = l.nx / 2;
  for (int k = 0; k < l.nz; ++k)
    for (int j = 0; j < l.ny; ++j)
      for (int i = flat_from - 1; i < l.nx; ++i) half.values[l.index(i, j, k)] = 0.25f;
  Mesh mesh = f.surface.mesh;
  RegularisationOptions o;
  o.iterations = 0;  // normals only
  o.projection_steps = 0;
  regularise(mesh, half, o, context().get());
  const std::vector<Vec3> faces = vertex_normals(mesh);
  const std::vector<float> packed = half.packed_with_gradient();
  std::size_t flat = 0, sloped = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    float s[4];
    sample_packed(packed, l, mesh.positions[v], s);
    const Vec3 g(s[1], s[2], s[3]);
    if (norm(g) > 1e-12f) {
      ++sloped;
      ASSERT_EQ(norm(mesh.normals[v] + normalized(g)), 0.0f) << v;
    } else {
      ++flat;
      ASSERT_EQ(norm(mesh.normals[v] - faces[v]), 0.0f) << v;
    }
  }
  std::printf("%zu vertices with a gradient, %zu on the flat half\n", sloped, flat);
  EXPECT_GT(flat, mesh.positions.size() / 5);
  EXPECT_GT(sloped, mesh.positions.size() / 5);
}
