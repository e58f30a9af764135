// Attribute sampling: agreement with APBS's own multivalue sampler on a real map; NaN handling.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include "nodes/apbs_runner.hpp"
#include "nodes/attribute_sampling.hpp"
#include "nodes/error.hpp"
#include "nodes/subprocess.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

constexpr const char* kMultivalue = "/usr/lib/apbs/tools/bin/multivalue";

// The zinc-finger potential map, computed once per test program.
const ApbsMap& zinc_finger_map() {
  static const ApbsMap map = [] {
    ApbsOptions o;
    o.cache_dir = test::scratch_dir("sampling_apbs_cache");
    return apbs_potential(test::data("zinc_fingers/1znf.pdb"), o);
  }();
  return map;
}

// Rounds to a multiple of 2⁻¹⁰ Å so that the decimal text, the float and APBS's double agree exactly.
float exact(double v) { return float(std::round(v * 1024.0) / 1024.0); }

struct Row {
  double x, y, z, value;
};

std::vector<Row> read_multivalue_csv(const std::string& path) {
  std::vector<Row> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream w(line);
    std::string sx, sy, sz, sv;
    if (!(w >> sx >> sy >> sz >> sv)) continue;
    rows.push_back({std::stod(sx), std::stod(sy), std::stod(sz), sv == "NaN" ? NAN : std::stod(sv)});
  }
  return rows;
}

}  // namespace

TEST(AttributeSampling, AgreesWithApbsMultivalue) {
  const ApbsMap& m = zinc_finger_map();
  const GridMap& map = m.map;
  const auto attribute = grid_attribute(map, "potential (dx: 1znf)");
  EXPECT_EQ(attribute->unit(), "kT/e");
  EXPECT_EQ(attribute->name(), "potential (dx: 1znf)");

  // Random points inside, then points just inside each face, and the far corner node.
  std::mt19937 rng(20140609);
  const Vec3 lo = map.origin, hi = map.upper();
  std::vector<Vec3> points;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto inside = [&](int a) { return lo[a] + 0.02 + unit(rng) * (hi[a] - lo[a] - 0.04); };
  for (int n = 0; n < 300; ++n) points.push_back(Vec3(exact(inside(0)), exact(inside(1)), exact(inside(2))));
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      for (int n = 0; n < 20; ++n) {
        Vec3 p(exact(inside(0)), exact(inside(1)), exact(inside(2)));
        const double offset = (1 + n % 5) / 1024.0;  // 1–5 thousandths of an Å inside the face
        p[axis] = side == 0 ? float(std::ceil((lo[axis] + offset) * 1024.0) / 1024.0)
                            : float(std::floor((hi[axis] - offset) * 1024.0) / 1024.0);
        points.push_back(p);
      }
  points.push_back(Vec3(float(std::floor(hi.x * 1024.0) / 1024.0), float(std::floor(hi.y * 1024.0) / 1024.0),
                         float(std::floor(hi.z * 1024.0) / 1024.0)));

  const std::string dir = test::scratch_dir("sampling_multivalue");
  {
    std::ofstream out(dir + "/points.txt");
    char line[128];
    for (const Vec3& p : points) {
      std::snprintf(line, sizeof line, "%.10f %.10f %.10f\n", double(p.x), double(p.y), double(p.z));
      out << line;
    }
  }
  // In the scratch directory: APBS tools write an io.mc log into their working directory.
  SubprocessOptions in_scratch;
  in_scratch.working_directory = dir;
  const SubprocessResult r = run_subprocess({kMultivalue, "points.txt", m.map_path, "out.csv"}, in_scratch);
  ASSERT_TRUE(r.ok()) << describe_failure("multivalue", r);
  const std::vector<Row> rows = read_multivalue_csv(dir + "/out.csv");
  ASSERT_GE(rows.size(), points.size());

  const std::vector<float> mine = sample_all(*attribute, points, "1znf");
  double max_rel = 0, max_abs = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3& p = points[i];
    // Match by coordinates (multivalue prints 7 significant digits, reorders and repeats rows).
    const Row* match = nullptr;
    for (const Row& row : rows) {
      const double tol = 1e-6 * std::max({1.0, std::fabs(row.x), std::fabs(row.y), std::fabs(row.z)}) * 10;
      if (std::fabs(row.x - p.x) <= tol && std::fabs(row.y - p.y) <= tol && std::fabs(row.z - p.z) <= tol) {
        match = &row;
        break;
      }
    }
    ASSERT_NE(match, nullptr) << "no multivalue row for point " << i;
    ASSERT_TRUE(std::isfinite(match->value)) << "multivalue gives NaN inside the map at point " << i;
    const double err = std::fabs(mine[i] - match->value);
    max_abs = std::max(max_abs, err);
    if (std::fabs(match->value) > 1e-2) max_rel = std::max(max_rel, err / std::fabs(match->value));
    EXPECT_LE(err, 1e-4 * std::fabs(match->value) + 1e-4) << "point " << i << ": " << mine[i] << " vs " << match->value;
  }
  std::printf("multivalue agreement over %zu points: max relative error %.2e (|phi| > 0.01), max absolute %.2e kT/e\n",
              points.size(), max_rel, max_abs);
}

TEST(AttributeSampling, OutsideTheMapIsReportedNotWrapped) {
  const GridMap& map = zinc_finger_map().map;
  const auto attribute = grid_attribute(map, "potential (dx: 1znf)");
  const Vec3 lo = map.origin, hi = map.upper(), mid = (lo + hi) * 0.5f;
  std::vector<Vec3> points{mid, mid + Vec3(1, 1, 1)};
  std::vector<float> values;
  attribute->sample(points, values);
  ASSERT_EQ(values.size(), 2u);
  EXPECT_TRUE(std::isfinite(values[0]) && std::isfinite(values[1]));
  // Just outside each face: NaN (the original code wrapped to the opposite face).
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 below = mid, above = mid;
    below[axis] = lo[axis] - 0.05f;
    above[axis] = hi[axis] + 0.05f;
    points.push_back(below);
    points.push_back(above);
  }
  attribute->sample(points, values);
  for (std::size_t i = 2; i < points.size(); ++i) EXPECT_TRUE(std::isnan(values[i])) << i;
  try {
    sample_all(*attribute, points, "member 1znf");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "member 1znf");
    const std::string msg = e.problem();
    EXPECT_NE(msg.find("6 of 8 points lie outside the map, e.g. ("), std::string::npos) << msg;
    char first[64];
    std::snprintf(first, sizeof first, "(%.3f, %.3f, %.3f)", double(points[2].x), double(points[2].y), double(points[2].z));
    EXPECT_NE(msg.find(first), std::string::npos) << msg;
  }
  EXPECT_THROW(grid_attribute(GridMap{}, "empty"), InputError);
}

TEST(AttributeSampling, CoulombAttributeIsThePotentialOfTheCharges) {
  Structure s;
  s.path = "two-charges.pqr";
  s.label = "two";
  s.has_charges = s.has_radii = true;
  Atom a;
  a.position = Vec3(0, 0, 0);
  a.charge = 1.0f;
  Atom b = a;
  b.position = Vec3(4, 0, 0);
  b.charge = -1.0f;
  s.atoms = {a, b};
  const auto attribute = coulomb_attribute(s);
  EXPECT_EQ(attribute->unit(), "kT/e");
  EXPECT_NE(attribute->name().find("coulomb"), std::string::npos);
  EXPECT_NE(attribute->name().find("two"), std::string::npos);
  const std::vector<Vec3> points{Vec3(-2, 0, 0), Vec3(2, 0, 0), Vec3(6, 0, 0), Vec3(2, 5, 0)};
  const std::vector<float> v = sample_all(*attribute, points, "two");
  std::vector<float> direct;
  coulomb_potential(s.atoms, points, direct);
  EXPECT_EQ(v, direct);
  EXPECT_GT(v[0], 0);
  EXPECT_NEAR(v[1], 0, 1e-6);  // midway between opposite charges
  EXPECT_LT(v[2], 0);
  EXPECT_NEAR(v[0], -v[2], 1e-5);

  Structure uncharged = s;
  uncharged.has_charges = false;
  try {
    coulomb_attribute(uncharged);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "two-charges.pqr");
  }
  CoulombOptions bad;
  bad.dielectric = -4;
  EXPECT_THROW(coulomb_attribute(s, bad), InputError);
}
