// OpenDX reader/writer: layout (z fastest in the file), trilinear sampling, NaN outside, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "nodes/error.hpp"
#include "nodes/opendx.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

// A trilinear function: trilinear interpolation reproduces it exactly.
double trilinear_function(double x, double y, double z) {
  return 0.75 - 0.5 * x + 0.25 * y + 0.125 * z + 0.03125 * x * y - 0.0625 * y * z + 0.01 * x * y * z;
}

GridMap anisotropic_map() {
  GridMap m;
  m.origin = Vec3(-3.25f, 1.5f, -0.75f);
  m.delta = Vec3(0.5f, 0.75f, 0.625f);
  m.nx = 7;
  m.ny = 5;
  m.nz = 4;
  m.values.resize(std::size_t(m.nx) * m.ny * m.nz);
  for (int k = 0; k < m.nz; ++k)
    for (int j = 0; j < m.ny; ++j)
      for (int i = 0; i < m.nx; ++i) {
        const double x = m.origin.x + i * double(m.delta.x), y = m.origin.y + j * double(m.delta.y),
                     z = m.origin.z + k * double(m.delta.z);
        m.values[m.index(i, j, k)] = float(trilinear_function(x, y, z));
      }
  return m;
}

// The APBS-style header for a 2×3×4 map, then `values` and the trailer.
std::string small_dx(const std::string& values, const std::string& counts = "2 3 4",
                     const std::string& delta1 = "delta 1.0 0.0 0.0", const std::string& items = "24") {
  return "# Data from APBS 3.4.1\n#\n# POTENTIAL (kT/e)\n#\n"
         "object 1 class gridpositions counts " + counts + "\n"
         "origin 1.0e+00 2.0e+00 3.0e+00\n" + delta1 + "\n"
         "delta 0.0 0.5 0.0\ndelta 0.000000e+00 0.000000e+00 2.5e-01\n"
         "object 2 class gridconnections counts " + counts + "\n"
         "object 3 class array type double rank 0 items " + items + " data follows\n" + values +
         "attribute \"dep\" string \"positions\"\n"
         "object \"regular positions regular connections\" class field\n"
         "component \"positions\" value 1\ncomponent \"connections\" value 2\ncomponent \"data\" value 3\n";
}

// 24 values in file order (z fastest): value = 100·i + 10·j + k.
std::string small_values() {
  std::string s;
  int n = 0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 4; ++k) s += std::to_string(100 * i + 10 * j + k) + (++n % 3 == 0 ? "\n" : " ");
  return s;
}

std::string write_dx(const std::string& name, const std::string& text) {
  const std::string path = test::scratch_dir("opendx_" + name) + "/map.dx";
  test::write_file(path, text);
  return path;
}

// The InputError message for reading text, or "" when it reads.
std::string read_error(const std::string& name, const std::string& text) {
  const std::string path = write_dx(name, text);
  try {
    read_opendx(path);
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), path);
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one-line message";
    return e.problem();
  }
  return "";
}

}  // namespace

TEST(OpenDx, FileOrderIsZFastestStorageIsXFastest) {
  const GridMap m = read_opendx(write_dx("order", small_dx(small_values())));
  ASSERT_EQ(m.nx, 2);
  ASSERT_EQ(m.ny, 3);
  ASSERT_EQ(m.nz, 4);
  EXPECT_EQ(m.origin, Vec3(1, 2, 3));
  EXPECT_EQ(m.delta, Vec3(1.0f, 0.5f, 0.25f));
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 4; ++k) {
        EXPECT_EQ(m.at(i, j, k), float(100 * i + 10 * j + k));
        EXPECT_EQ(m.values[std::size_t(i) + 2 * (std::size_t(j) + 3 * k)], float(100 * i + 10 * j + k));
      }
  // Node positions follow the anisotropic deltas.
  EXPECT_FLOAT_EQ(m.sample(Vec3(2.0f, 3.0f, 3.75f)), 123.0f);
  EXPECT_FLOAT_EQ(m.sample(Vec3(1.5f, 2.25f, 3.125f)), 50.0f + 5.0f + 0.5f);
}

TEST(OpenDx, WriteReadRoundTripAndExactTrilinear) {
  const GridMap m = anisotropic_map();
  const std::string path = test::scratch_dir("opendx_roundtrip") + "/m.dx";
  write_opendx(path, m);
  const GridMap r = read_opendx(path);
  ASSERT_EQ(r.nx, m.nx);
  ASSERT_EQ(r.ny, m.ny);
  ASSERT_EQ(r.nz, m.nz);
  EXPECT_EQ(r.origin, m.origin);
  EXPECT_EQ(r.delta, m.delta);
  EXPECT_EQ(r.values, m.values);  // 9 significant digits round-trip floats exactly
  EXPECT_FALSE(test::file_exists(path + ".tmp")) << "no temporary left behind";

  std::mt19937 rng(7);
  const Vec3 lo = m.origin, hi = m.upper();
  std::uniform_real_distribution<float> ux(lo.x, hi.x), uy(lo.y, hi.y), uz(lo.z, hi.z);
  for (int n = 0; n < 500; ++n) {
    const Vec3 p(ux(rng), uy(rng), uz(rng));
    ASSERT_TRUE(r.contains(p));
    EXPECT_NEAR(r.sample(p), trilinear_function(p.x, p.y, p.z), 2e-6) << p.x << " " << p.y << " " << p.z;
  }
}

TEST(OpenDx, OutsideEveryFaceIsNaNAndNeverWraps) {
  const GridMap m = anisotropic_map();
  const Vec3 lo = m.origin, hi = m.upper(), mid = (lo + hi) * 0.5f;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      for (float gap : {0.01f, 0.5f * m.delta[axis], m.delta[axis] * float(axis == 0 ? m.nx : 3)}) {
        Vec3 out = mid, on = mid;
        on[axis] = side == 0 ? lo[axis] : hi[axis];
        out[axis] = side == 0 ? lo[axis] - gap : hi[axis] + gap;
        EXPECT_FALSE(m.contains(out)) << "axis " << axis << " side " << side << " gap " << gap;
        EXPECT_TRUE(std::isnan(m.sample(out))) << "axis " << axis << " side " << side << " gap " << gap;
        // On the face itself the value is the face's own (not the opposite face's).
        ASSERT_TRUE(m.contains(on));
        EXPECT_NEAR(m.sample(on), trilinear_function(on.x, on.y, on.z), 2e-6);
      }
    }
  // Far outside (a whole box length away, which a modulo wrap would map back inside).
  EXPECT_TRUE(std::isnan(m.sample(hi + (hi - lo))));
  EXPECT_TRUE(std::isnan(m.sample(lo - (hi - lo))));
  EXPECT_TRUE(std::isnan(m.sample(Vec3(NAN, mid.y, mid.z))));
}

TEST(OpenDx, ReadsAnApbsStyleHeaderWithCommentsAndFloatType) {
  std::string text = small_dx(small_values());
  text.replace(text.find("type double"), 11, "type float");
  text.insert(text.find("origin"), "# a comment line\n");
  const GridMap m = read_opendx(write_dx("float", text));
  EXPECT_EQ(m.at(1, 2, 3), 123.0f);
}

TEST(OpenDx, MissingAndEmptyFiles) {
  const std::string dir = test::scratch_dir("opendx_missing");
  try {
    read_opendx(dir + "/nope.dx");
    FAIL() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), dir + "/nope.dx");
  }
  EXPECT_NE(read_error("empty", "").find("empty"), std::string::npos);
  EXPECT_NE(read_error("blank", "\n  \n").find("empty"), std::string::npos);
}

TEST(OpenDx, WrongCounts) {
  // items disagrees with counts.
  EXPECT_NE(read_error("items", small_dx(small_values(), "2 3 4", "delta 1.0 0.0 0.0", "23")).find("wrong counts"),
            std::string::npos);
  // counts too small for the values.
  EXPECT_NE(read_error("small", small_dx(small_values(), "2 3 3", "delta 1.0 0.0 0.0", "18")).find("more values"),
            std::string::npos);
  // a counts line with two numbers, with a non-number, with a zero.
  EXPECT_NE(read_error("two", small_dx(small_values(), "2 3")).find("counts"), std::string::npos);
  EXPECT_NE(read_error("word", small_dx(small_values(), "2 x 4")).find("counts"), std::string::npos);
  EXPECT_NE(read_error("zero", small_dx(small_values(), "2 0 4")).find("wrong counts"), std::string::npos);
  // no gridpositions object at all.
  std::string text = small_dx(small_values());
  text.erase(text.find("object 1"), text.find("origin") - text.find("object 1"));
  EXPECT_NE(read_error("nocounts", text).find("gridpositions"), std::string::npos);
}

TEST(OpenDx, FewerValuesThanCounts) {
  std::string values = small_values();
  values.erase(values.rfind(' '));  // drop the last values
  values += "\n";
  EXPECT_NE(read_error("fewer", small_dx(values)).find("fewer values than counts"), std::string::npos);
}

TEST(OpenDx, NonOrthogonalAndNonPositiveDeltas) {
  EXPECT_NE(read_error("skew", small_dx(small_values(), "2 3 4", "delta 1.0 0.2 0.0")).find("non-orthogonal"),
            std::string::npos);
  EXPECT_NE(read_error("swap", small_dx(small_values(), "2 3 4", "delta 0.0 1.0 0.0")).find("non-orthogonal"),
            std::string::npos);
  EXPECT_NE(read_error("neg", small_dx(small_values(), "2 3 4", "delta -1.0 0.0 0.0")).find("non-positive"),
            std::string::npos);
  EXPECT_NE(read_error("zero", small_dx(small_values(), "2 3 4", "delta 0.0 0.0 0.0")).find("non-positive"),
            std::string::npos);
  std::string two = small_dx(small_values());
  two.erase(two.find("delta 0.0 0.5"), std::string("delta 0.0 0.5 0.0\n").size());
  EXPECT_NE(read_error("twodeltas", two).find("delta"), std::string::npos);
}

TEST(OpenDx, GarbageValues) {
  std::string values = small_values();
  values.replace(values.find("110"), 3, "1.1.0");
  const std::string e1 = read_error("garbage", small_dx(values));
  EXPECT_NE(e1.find("garbage value '1.1.0'"), std::string::npos) << e1;
  values = small_values();
  values.replace(values.find("12"), 2, "abc");
  EXPECT_NE(read_error("letters", small_dx(values)).find("garbage value 'abc'"), std::string::npos);
  values = small_values();
  values.replace(values.find("13"), 2, "nan");
  EXPECT_NE(read_error("nan", small_dx(values)).find("garbage value 'nan'"), std::string::npos);
}

TEST(OpenDx, TruncatedFiles) {
  const std::string full = small_dx(small_values());
  // Cut inside the values.
  const std::string cut_values = full.substr(0, full.find("112"));
  EXPECT_NE(read_error("cutvalues", cut_values).find("truncated file"), std::string::npos);
  // Cut inside the header (before "data follows").
  const std::string cut_header = full.substr(0, full.find("object 2"));
  EXPECT_NE(read_error("cutheader", cut_header).find("truncated file"), std::string::npos);
  // A written map cut in half on disk.
  const std::string path = test::scratch_dir("opendx_halved") + "/m.dx";
  write_opendx(path, anisotropic_map());
  const std::string text = test::read_file(path);
  EXPECT_NE(read_error("halved", text.substr(0, text.size() / 2)).find("truncated"), std::string::npos);
}

TEST(OpenDx, NotAMapAtAll) {
  EXPECT_NE(read_error("pdb", test::read_file(test::data("zinc_fingers/1znf.pdb"))).find("unexpected header line"),
            std::string::npos);
}
