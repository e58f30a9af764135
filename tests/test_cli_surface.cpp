// 'surfdiff surface': a real run, and every bad input gives one clear line, exit ≠ 0, no output.
#include <gtest/gtest.h>

#include <filesystem>

#include "nodes/mesh.hpp"
#include "nodes/ply.hpp"
#include "test_support.hpp"

using namespace surfdiff;

TEST(SurfaceCommand, WritesAClosedMeshAndReportsSizesAndTimes) {
  const std::string dir = test::scratch_dir("cli_surface_ok");
  const std::string out = dir + "/1znf.ply";
  const auto r = test::run({test::surfdiff_binary(), "surface", test::data("zinc_fingers/1znf.pdb"),
                            "-o", out, "--spacing", "1.0"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* key : {"#Vox", "#V", "#triangles", "t_vol", "t_mesh"})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << "\n" << r.out;
  const PlyData ply = read_ply(out);
  EXPECT_GT(ply.mesh.positions.size(), 1000u);
  EXPECT_EQ(ply.mesh.normals.size(), ply.mesh.positions.size());
  EXPECT_TRUE(mesh_topology(ply.mesh).closed_manifold());
  // The vertex count printed is the one written.
  EXPECT_NE(r.out.find("#V " + std::to_string(ply.mesh.positions.size())), std::string::npos) << r.out;
  // No temporary files left beside it.
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
}

struct BadCase {
  const char* name;
  std::vector<std::string> extra_args;  // after "surface IN -o OUT"
  std::string content;                  // written to IN; empty name = use `path` as is
  std::string path;                     // used when content is not written
  std::string expect_in_message;        // the file or option named
};

class SurfaceBadInput : public ::testing::TestWithParam<int> {};

TEST(SurfaceCommand, BadInputIsOneClearLineAndLeavesNoOutput) {
  const std::string dir = test::scratch_dir("cli_surface_bad");
  const std::string good = test::data("zinc_fingers/1znf.pdb");
  std::string garbage(4096, '\0');
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = char((i * 7919u + 13u) % 256u);
  const std::vector<BadCase> cases = {
      {"missing", {}, "", dir + "/does_not_exist.pdb", "does_not_exist.pdb"},
      {"empty", {}, "", dir + "/empty.pdb", "empty.pdb"},
      {"garbage", {}, garbage, dir + "/garbage.pdb", "garbage.pdb"},
      {"no_atoms", {}, "HEADER    NOTHING HERE\nREMARK   1 no coordinates\nEND\n", dir + "/no_atoms.pdb", "no_atoms.pdb"},
      {"empty_selection", {"--chains", "Q"}, "", good, "1znf.pdb"},
      {"spacing_zero", {"--spacing", "0"}, "", good, "--spacing"},
      {"spacing_negative", {"--spacing", "-0.5"}, "", good, "--spacing"},
      {"iso_zero", {"--iso", "0"}, "", good, "--iso"},
      {"iso_negative", {"--iso", "-1"}, "", good, "--iso"},
  };
  test::write_file(dir + "/empty.pdb", "");
  for (const BadCase& c : cases) {
    if (!c.content.empty()) test::write_file(c.path, c.content);
    const std::string out = dir + "/" + c.name + ".ply";
    std::vector<std::string> argv = {test::surfdiff_binary(), "surface", c.path, "-o", out};
    argv.insert(argv.end(), c.extra_args.begin(), c.extra_args.end());
    const auto r = test::run(argv);
    EXPECT_NE(r.exit_code, 0) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(c.expect_in_message), std::string::npos) << c.name << ": " << r.out;
    EXPECT_EQ(r.out.find("surfdiff: error: "), 0u) << c.name << ": " << r.out;
    // One line.
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.name << ": " << r.out;
    EXPECT_FALSE(test::file_exists(out)) << c.name;
  }
  // An output directory that does not exist: the error names the output path.
  const auto r = test::run({test::surfdiff_binary(), "surface", good, "-o", dir + "/no/such/dir/out.ply"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("no/such/dir/out.ply"), std::string::npos) << r.out;
}
