// The interactive viewer under a virtual display (xvfb-run -a): it starts on a real pair, draws,
// saves a screenshot after N frames and exits 0; an ensemble directory opens computed pairs and
// says so for missing ones; without a display it fails with a hint. Also checks that the binary
// imports no gl* function directly (all GL goes through the loaded table).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "render/colour_ramp.hpp"
#include "render/png_io.hpp"
#include "render/scene_renderer.hpp"
#include "test_support.hpp"

using namespace surfdiff;
using namespace surfdiff::render;

namespace {

bool have(const std::string& program) {
  return test::run({"sh", "-c", "command -v " + program + " >/dev/null"}).exit_code == 0;
}

std::string pair_dir(const std::string& name, const std::string& s, const std::string& t, const char* potential) {
  const std::string dir = test::scratch_dir(name) + "/pair";
  const auto r = test::run({test::surfdiff_binary(), "pair", test::data(s), test::data(t), "-o", dir, "--spacing", "1.5",
                            "--potential", potential});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return dir;
}

test::CommandResult view(const std::vector<std::string>& args) {
  std::vector<std::string> argv{"xvfb-run", "-a", test::surfdiff_binary(), "view"};
  argv.insert(argv.end(), args.begin(), args.end());
  return test::run(argv);
}

int count(const Image& im, int x0, int y0, int x1, int y1, bool (*pred)(const Rgba&)) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) n += pred(im.at(x, y));
  return n;
}

}  // namespace

TEST(Viewer, DrawsARealPairAndSavesAScreenshot) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed";
  const std::string dir = pair_dir("viewer_pair", "pqr_electrostatics/2LZT-ASH66.pqr", "pqr_electrostatics/2LZT-ASP66.pqr",
                                   "coulomb");
  const std::string shot = test::scratch_dir("viewer_pair_shot") + "/frame.png";
  const auto r = view({dir, "--screenshot", shot, "--frames", "5", "--size", "800x600"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Image im = read_png(shot);
  ASSERT_EQ(im.width, 800);
  ASSERT_EQ(im.height, 600);
  // The surface fills the middle, the colour bar (d_phi, saturated at its top) sits at the right,
  // and the ImGui control panel (its blue title bar) at the top left.
  static const Rgba bg = to_rgba(SceneStyle{}.background);
  EXPECT_GT(count(im, 400, 150, 700, 450, [](const Rgba& c) { return c != bg && c.r > 150; }), 20000);
  EXPECT_GT(count(im, 680, 0, 800, 600, [](const Rgba& c) { return c.r > 240 && c.g < 20 && c.b < 20; }), 50);
  EXPECT_GT(count(im, 0, 30, 400, 80, [](const Rgba& c) {
              const Hsv h = to_hsv(to_colour(c));
              return h.s > 0.4f && std::fabs(h.h - 215) < 15;
            }), 500);
}

TEST(Viewer, EnsembleDirectoryOpensComputedPairsOnly) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed";
  const std::string pair = pair_dir("viewer_ensemble_pair", "zinc_fingers/1zaa1.pdb", "zinc_fingers/1zaa2.pdb", "none");
  const std::string ens = test::scratch_dir("viewer_ensemble");
  // G of 1zaa1/1zaa2 from real runs (see test_matrix_plot.cpp); only 0 -> 1 is on disk.
  test::write_file(ens + "/G.csv", ",1zaa1,1zaa2\n1zaa1,0.0000,0.9187\n1zaa2,1.1048,0.0000\n");
  std::filesystem::create_directories(ens + "/pairs");
  std::filesystem::create_directory_symlink(pair, ens + "/pairs/0_1");
  const std::string shot = ens + "/frame.png";
  auto r = view({ens, "--open", "0,1", "--screenshot", shot, "--frames", "3", "--size", "900x700"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("opened 1zaa1 -> 1zaa2"), std::string::npos) << r.out;
  const Image im = read_png(shot);
  static const Rgba bg = to_rgba(SceneStyle{}.background);
  EXPECT_GT(count(im, 450, 150, 850, 550, [](const Rgba& c) { return c != bg; }), 20000);  // the pair is drawn
  // The matrix window: white plot background with the heatmap.
  EXPECT_GT(count(im, 0, 400, 450, 700, [](const Rgba& c) { return c.r == 255 && c.g == 255 && c.b == 255; }), 5000);
  r = view({ens, "--open", "1,0", "--frames", "2"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("not computed"), std::string::npos) << r.out;
  r = view({ens, "--open", "5,0", "--frames", "2"});
  EXPECT_NE(r.out.find("no cell 5,0"), std::string::npos) << r.out;
}

TEST(Viewer, FailsCleanlyWithoutADisplayOrOnABadDirectory) {
  const std::string dir = test::scratch_dir("viewer_errors");
  auto r = test::run({"env", "-u", "DISPLAY", "-u", "WAYLAND_DISPLAY", test::surfdiff_binary(), "view", dir});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("neither a pair"), std::string::npos) << r.out;  // checked before any window
  test::write_file(dir + "/G.csv", ",a\na,0\n");
  r = test::run({"env", "-u", "DISPLAY", "-u", "WAYLAND_DISPLAY", test::surfdiff_binary(), "view", dir, "--frames", "1"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("xvfb-run"), std::string::npos) << r.out;
  r = test::run({test::surfdiff_binary(), "view", dir, "--screenshot", dir + "/x.png"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("--frames"), std::string::npos) << r.out;
}

TEST(Viewer, BinaryCallsNoGlFunctionDirectly) {
  // OSMesa exports the whole gl* API; the window's driver must not be shadowed by it, so every
  // GL call goes through GlApi (loaded from OSMesaGetProcAddress or glfwGetProcAddress). OSMesa
  // itself is opened (RTLD_LOCAL) on the first off-screen context: the binary neither imports
  // its functions nor needs the library at start.
  if (!have("nm")) GTEST_SKIP() << "nm (binutils) is not installed";
  const auto r = test::run({"nm", "-D", "--undefined-only", test::surfdiff_binary()});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::istringstream in(r.out);
  std::string line;
  int osmesa = 0, glfw = 0;
  while (std::getline(in, line)) {
    const std::string sym = line.substr(line.find_last_of(' ') + 1);
    EXPECT_FALSE(sym.rfind("gl", 0) == 0 && sym.rfind("glfw", 0) != 0) << "direct GL import: " << sym;
    osmesa += sym.rfind("OSMesa", 0) == 0;
    glfw += sym.rfind("glfw", 0) == 0;
  }
  EXPECT_EQ(osmesa, 0);
  EXPECT_GT(glfw, 0);
  if (!have("readelf")) return;
  const auto d = test::run({"readelf", "-d", test::surfdiff_binary()});
  ASSERT_EQ(d.exit_code, 0) << d.out;
  EXPECT_NE(d.out.find("libglfw"), std::string::npos) << d.out;
  EXPECT_EQ(d.out.find("libOSMesa"), std::string::npos) << d.out;
}
