// Marching tetrahedra: analytic sphere area, closed 2-manifolds on real proteins, active cells.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "nodes/gaussian_density.hpp"
#include "nodes/marching_tetrahedra.hpp"
#include "nodes/pair_lattice.hpp"
#include "nodes/structure.hpp"
#include "opencl/context.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {
std::shared_ptr<ocl::Context> context() {
  static auto ctx = ocl::Context::create("auto");
  return ctx;
}

Surface surface_of(const std::vector<DensityAtom>& atoms, float spacing) {
  DensityOptions o;
  o.spacing = spacing;
  const Density d = gaussian_density(atoms, density_lattice(atoms, o), o, context().get());
  return marching_tetrahedra(d.field, {o.iso});
}
}  // namespace

TEST(MarchingTetrahedra, OneAtomGivesTheAnalyticSphereAndConvergesWithSpacing) {
  const float sigma = 1.7f;
  const float r = sigma * std::sqrt(2.0f * std::log(1.0f / 0.5f));
  const double exact = 4.0 * M_PI * r * r;
  double previous_error = 1e9;
  for (float spacing : {0.5f, 0.25f, 0.125f}) {
    const Surface s = surface_of({{Vec3(0.31f, -0.17f, 0.05f), sigma}}, spacing);
    const double area = surface_area(s.mesh);
    const double error = std::fabs(area - exact) / exact;
    std::printf("sphere r = %.4f A, spacing %.3f: area %.4f vs %.4f (error %.4f %%), %zu vertices\n",
                r, spacing, area, exact, 100 * error, s.mesh.positions.size());
    EXPECT_LT(error, previous_error);
    previous_error = error;
    const MeshTopology t = mesh_topology(s.mesh);
    EXPECT_TRUE(t.closed_manifold());
    EXPECT_EQ(t.components, 1);
    EXPECT_EQ(t.euler(), 2);
    // Outward: normals point away from the atom.
    for (std::size_t v = 0; v < s.mesh.positions.size(); v += 97)
      EXPECT_GT(dot(s.mesh.normals[v], s.mesh.positions[v] - Vec3(0.31f, -0.17f, 0.05f)), 0.0f);
  }
  EXPECT_LT(previous_error, 0.01);  // within 1 % at the finest spacing
}

TEST(MarchingTetrahedra, TrianglesFaceOutwardBySignedVolume) {
  const Surface s = surface_of({{Vec3(0, 0, 0), 1.5f}, {Vec3(2.0f, 0, 0), 1.5f}}, 0.4f);
  // Divergence theorem: with outward orientation the signed volume is positive.
  double volume = 0;
  for (const Triangle& t : s.mesh.triangles)
    volume += dot(s.mesh.positions[t[0]], cross(s.mesh.positions[t[1]], s.mesh.positions[t[2]])) / 6.0;
  EXPECT_GT(volume, 0);
}

class RealProtein : public ::testing::TestWithParam<const char*> {};

TEST_P(RealProtein, SurfaceIsAClosedOrientedManifold) {
  const auto members = read_structures(test::data(GetParam()));
  DensityOptions o;
  o.spacing = 1.0f;
  const auto atoms = density_atoms(members.at(0), o);
  const Density d = gaussian_density(atoms, density_lattice(atoms, o), o, context().get());
  const Surface s = marching_tetrahedra(d.field, {o.iso});
  const MeshTopology t = mesh_topology(s.mesh);
  std::printf("%s: V %zu, E %zu, F %zu, components %d, chi %d, genus %d\n", GetParam(), t.vertices,
              t.edges, t.triangles, t.components, t.euler(), t.genus());
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.misoriented_edges, 0u);
  EXPECT_EQ(t.duplicate_vertices, 0u);
  EXPECT_EQ(t.unused_vertices, 0u);
  EXPECT_EQ(3 * t.triangles, 2 * t.edges);  // every edge in exactly two triangles
  EXPECT_TRUE(t.closed_manifold());
  // χ = 2·(components − handles), component by component.
  EXPECT_EQ(t.euler(), 2 * (t.components - t.genus()));
  // Active cells: exactly those whose corners straddle iso, and every vertex lies in one.
  EXPECT_EQ(s.active, active_cells(d.field, o.iso));
  for (std::size_t v = 0; v < s.mesh.positions.size(); v += 13) {
    const Vec3 u = s.lattice.to_lattice(s.mesh.positions[v]);
    bool in_active = false;
    for (int c = 0; c < 8 && !in_active; ++c) {
      const int i = int(std::floor(u.x - 1e-4f + (c & 1) * 2e-4f));
      const int j = int(std::floor(u.y - 1e-4f + (c >> 1 & 1) * 2e-4f));
      const int k = int(std::floor(u.z - 1e-4f + (c >> 2 & 1) * 2e-4f));
      in_active = s.active[s.lattice.index(i, j, k)] != 0;
    }
    EXPECT_TRUE(in_active) << "vertex " << v;
  }
  // Without normals (what a member asks for: its regularisation makes them): the same mesh.
  const Surface bare = marching_tetrahedra(d.field, {o.iso, false});
  EXPECT_EQ(bare.mesh.positions, s.mesh.positions);
  EXPECT_EQ(bare.mesh.triangles, s.mesh.triangles);
  EXPECT_EQ(bare.active, s.active);
  EXPECT_TRUE(bare.mesh.normals.empty());
  EXPECT_EQ(s.mesh.normals.size(), s.mesh.positions.size());
  // In a larger lattice (a pair's), the copied mask is the mask computed there.
  Lattice wider = d.field.lattice;
  wider.origin = wider.origin - Vec3(2, 3, 1) * wider.spacing;
  wider.nx += 7, wider.ny += 3, wider.nz += 5;
  const ScalarField embedded = embed(d.field, wider);
  EXPECT_EQ(embed_active_cells(d.field, s.active, s.iso, embedded, o.iso), active_cells(embedded, o.iso));
}

// A density at iso on its lattice's face makes active cells that reach beyond the face once it
// is embedded; the copied mask lacks them, so embed_active_cells must compute them instead.
TEST(MarchingTetrahedra, EmbeddedActiveCellsOfADensityThatTouchesItsFace) {
  ScalarField f;
  f.lattice = Lattice::covering({0, 0, 0}, {5, 4, 6}, 1.0f, 0.0f);
  f.values.assign(f.lattice.voxels(), 0.2f);
  f.values[f.lattice.index(2, 2, 3)] = 0.9f;               // inside, away from the faces
  f.values[f.lattice.index(f.lattice.nx - 1, 1, 2)] = 0.7f;  // on the upper x face
  const Surface s = marching_tetrahedra(f, {0.5f});
  Lattice wider = f.lattice;
  wider.origin = wider.origin - Vec3(1, 1, 1);
  wider.nx += 3, wider.ny += 2, wider.nz += 2;
  const ScalarField embedded = embed(f, wider);
  const std::vector<std::uint8_t> computed = active_cells(embedded, 0.5f);
  std::vector<std::uint8_t> copied(wider.voxels(), 0);
  for (int k = 0; k < f.lattice.nz; ++k)
    for (int j = 0; j < f.lattice.ny; ++j)
      for (int i = 0; i < f.lattice.nx; ++i) copied[wider.index(i + 1, j + 1, k + 1)] = s.active[f.lattice.index(i, j, k)];
  ASSERT_NE(copied, computed) << "the face value should activate a cell beyond the face";
  EXPECT_EQ(embed_active_cells(f, s.active, 0.5f, embedded, 0.5f), computed);
  f.values[f.lattice.index(f.lattice.nx - 1, 1, 2)] = 0.2f;  // below iso again: the copy holds
  const Surface below = marching_tetrahedra(f, {0.5f});
  const ScalarField embedded_below = embed(f, wider);
  EXPECT_EQ(embed_active_cells(f, below.active, 0.5f, embedded_below, 0.5f), active_cells(embedded_below, 0.5f));
}

INSTANTIATE_TEST_SUITE_P(SharedData, RealProtein,
                         ::testing::Values("calb/1tca.pdb", "adk/adk_open.pdb", "adk/adk_closed.pdb",
                                           "tim/4mkn.pdb", "zinc_fingers/1znf.pdb",
                                           "pqr_electrostatics/2LZT-ASP66.pqr"));
