// Gaussian density: the OpenCL gather agrees with the serial reference; the cut-off and the
// OpenVDB copy behave; bad options are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "nodes/error.hpp"
#include "nodes/gaussian_density.hpp"
#include "nodes/marching_tetrahedra.hpp"
#include "nodes/structure.hpp"
#include "nodes/vdb_density.hpp"
#include "opencl/context.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {
std::shared_ptr<ocl::Context> context() {
  static auto ctx = ocl::Context::create("auto");
  return ctx;
}
}  // namespace

TEST(GaussianDensity, SingleAtomMatchesTheClosedForm) {
  DensityOptions o;
  o.spacing = 0.5f;
  const std::vector<DensityAtom> atoms = {{Vec3(0.1f, -0.2f, 0.3f), 1.5f}};
  const Lattice l = density_lattice(atoms, o);
  const Density d = gaussian_density(atoms, l, o, context().get());
  float worst = 0;
  for (int k = 0; k < l.nz; k += 3)
    for (int j = 0; j < l.ny; j += 3)
      for (int i = 0; i < l.nx; i += 3) {
        const Vec3 p = l.node(i, j, k) - atoms[0].position;
        const float r2 = dot(p, p);
        const float expect = r2 < (4 * 1.5f) * (4 * 1.5f) ? std::exp(-r2 / (2 * 1.5f * 1.5f)) : 0.0f;
        worst = std::max(worst, std::fabs(d.field.at(i, j, k) - expect));
      }
  EXPECT_LT(worst, 2e-6f);
}

TEST(GaussianDensity, OpenCLAgreesWithTheSerialReferenceOnCALB) {
  const auto members = read_structures(test::data("calb/1tca.pdb"));
  DensityOptions o;
  o.spacing = 1.0f;
  const auto atoms = density_atoms(members.at(0), o);
  const Lattice l = density_lattice(atoms, o);
  const Density cl = gaussian_density(atoms, l, o, context().get());
  const Density ref = gaussian_density(atoms, l, o, nullptr);
  ASSERT_EQ(cl.field.values.size(), ref.field.values.size());
  float worst = 0, peak = 0;
  for (std::size_t n = 0; n < ref.field.values.size(); ++n) {
    worst = std::max(worst, std::fabs(cl.field.values[n] - ref.field.values[n]));
    peak = std::max(peak, ref.field.values[n]);
  }
  EXPECT_GT(peak, 1.0f);  // overlapping atoms
  EXPECT_LT(worst, 1e-5f * peak);
  // The OpenVDB grid stores the non-zero voxels only, with their values.
  const SparseDensity sparse = sparse_density(cl);
  EXPECT_GT(sparse.active_voxels, 0u);
  EXPECT_LT(sparse.active_voxels, l.voxels());
  std::size_t nonzero = 0;
  for (float v : cl.field.values) nonzero += v != 0.0f;
  EXPECT_EQ(sparse.active_voxels, nonzero);
  std::printf("1tca @1.0 A: %d x %d x %d = %zu voxels, %zu stored in the VDB grid\n", l.nx, l.ny,
              l.nz, l.voxels(), sparse.active_voxels);
}

// `surface --vdb`: the grid is made from the dense values when asked for, and the file OpenVDB
// reads back holds every non-zero value at its node, in the lattice's frame.
TEST(GaussianDensity, VdbFileHoldsEveryNonZeroValue) {
  const auto members = read_structures(test::data("zinc_fingers/1znf.pdb"));
  DensityOptions o;
  o.spacing = 1.0f;
  const auto atoms = density_atoms(members.at(0), o);
  const Density d = gaussian_density(atoms, density_lattice(atoms, o), o, nullptr);
  const std::string path = test::scratch_dir("vdb_file") + "/density.vdb";
  write_vdb(sparse_density(d), path);
  openvdb::io::File file(path);
  file.open();
  const openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
  file.close();
  ASSERT_TRUE(grid);
  const Lattice& l = d.field.lattice;
  const openvdb::Vec3d origin = grid->indexToWorld(openvdb::Vec3d(0, 0, 0));
  EXPECT_NEAR(origin.x(), l.origin.x, 1e-5);
  EXPECT_NEAR(origin.z(), l.origin.z, 1e-5);
  EXPECT_NEAR(grid->voxelSize().x(), l.spacing, 1e-6);
  const openvdb::FloatGrid::ConstAccessor at = grid->getConstAccessor();
  std::size_t nonzero = 0, wrong = 0;
  for (int k = 0; k < l.nz; ++k)
    for (int j = 0; j < l.ny; ++j)
      for (int i = 0; i < l.nx; ++i) {
        const float v = d.field.values[l.index(i, j, k)];
        nonzero += v != 0.0f;
        wrong += at.getValue(openvdb::Coord(i, j, k)) != v;
      }
  EXPECT_GT(nonzero, 1000u);
  EXPECT_EQ(grid->activeVoxelCount(), nonzero);
  EXPECT_EQ(wrong, 0u);
}

TEST(GaussianDensity, CutoffBeyondFourSigmaBarelyMovesTheSurface) {
  const auto members = read_structures(test::data("zinc_fingers/1znf.pdb"));
  DensityOptions o;
  o.spacing = 0.5f;
  const auto atoms = density_atoms(members.at(0), o);
  const Lattice l = density_lattice(atoms, o);
  double area[3];
  const float cutoffs[3] = {2.0f, 4.0f, 8.0f};
  for (int c = 0; c < 3; ++c) {
    o.cutoff_sigma = cutoffs[c];
    const Density d = gaussian_density(atoms, l, o, context().get());
    area[c] = surface_area(marching_tetrahedra(d.field).mesh);
  }
  const double rel_4_8 = std::fabs(area[1] - area[2]) / area[2];
  const double rel_2_8 = std::fabs(area[0] - area[2]) / area[2];
  std::printf("1znf area @0.5 A: cutoff 2σ %.1f, 4σ %.1f, 8σ %.1f A^2 (4 vs 8: %.2e, 2 vs 8: %.2e)\n",
              area[0], area[1], area[2], rel_4_8, rel_2_8);
  EXPECT_LT(rel_4_8, 1e-3);   // the default 4σ is within 0.1 % of the original's 8σ
  EXPECT_GT(rel_2_8, rel_4_8);  // and a 2σ cut-off visibly changes it
}

TEST(GaussianDensity, HydrogensAreLeftOutUnlessAsked) {
  const auto md = read_structures(test::data("calb/1tca_md_frame2050.pdb"));
  DensityOptions o;
  const std::size_t heavy = density_atoms(md.at(0), o).size();
  o.include_hydrogens = true;
  const std::size_t all = density_atoms(md.at(0), o).size();
  EXPECT_EQ(all, md.at(0).atoms.size());
  EXPECT_LT(heavy, all / 2 + all / 4);
}

TEST(GaussianDensity, BadOptionsAreRefusedByName) {
  const std::vector<DensityAtom> atoms = {{Vec3(0, 0, 0), 1.5f}};
  auto message = [&](DensityOptions o) {
    try {
      density_lattice(atoms, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  DensityOptions o;
  o.spacing = 0;
  EXPECT_EQ(message(o).rfind("--spacing:", 0), 0u) << message(o);
  o = {};
  o.spacing = -1;
  EXPECT_EQ(message(o).rfind("--spacing:", 0), 0u);
  o = {};
  o.iso = 0;
  EXPECT_EQ(message(o).rfind("--iso:", 0), 0u);
  o = {};
  o.iso = -0.5f;
  EXPECT_EQ(message(o).rfind("--iso:", 0), 0u);
  o = {};
  o.radius_scale = 0;
  EXPECT_EQ(message(o).rfind("--radius-scale:", 0), 0u);
  o = {};
  o.cutoff_sigma = 0.5f;
  EXPECT_EQ(message(o).rfind("--cutoff:", 0), 0u);
  o = {};
  o.spacing = 0.001f;  // ~ 2.7e10 voxels: refused before allocating
  EXPECT_NE(message(o).find("budget"), std::string::npos) << message(o);
}
