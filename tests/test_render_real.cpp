// Renders of real pairs from ../shared/data: lysozyme ASH66 -> ASP66 (the difference must be
// most saturated around residue 66), CALB crystal -> MD frame (through the CLI: not blank,
// turntable, deterministic, clean errors), and both backbones drawn in the target frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "render/comparative_view.hpp"
#include "render/pair_scene.hpp"
#include "render/png_io.hpp"
#include "render/snapshot.hpp"
#include "test_support.hpp"

using namespace surfdiff;
using namespace surfdiff::render;

namespace {

std::string run_pair(const std::string& name, const std::string& s, const std::string& t, const std::string& spacing,
                     const std::string& potential) {
  const std::string dir = test::scratch_dir(name) + "/pair";
  const auto r = test::run({test::surfdiff_binary(), "pair", test::data(s), test::data(t), "-o", dir, "--spacing",
                            spacing, "--potential", potential});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return dir;
}

// Each test computes its own pair (ctest may run the tests of this file in parallel).
std::string lysozyme_pair(const std::string& name) {
  return run_pair(name, "pqr_electrostatics/2LZT-ASH66.pqr", "pqr_electrostatics/2LZT-ASP66.pqr", "1.0", "coulomb");
}

std::string calb_pair(const std::string& name) {
  return run_pair(name, "calb/1tca.pdb", "calb/1tca_md_frame2050.pdb", "1.5", "none");
}

float saturation(const Rgba& c) { return to_hsv(to_colour(c)).s; }
float hue(const Rgba& c) { return to_hsv(to_colour(c)).h; }
float hue_distance(float a, float b) { return std::min(std::fabs(a - b), 360 - std::fabs(a - b)); }

std::size_t surface_pixels(const Image& im, Rgba bg) {
  std::size_t n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) n += !(im.at(x, y) == bg);
  return n;
}

Vec3 centroid_of_residue(const Structure& s, int seqid) {
  Vec3 c;
  int n = 0;
  for (const Atom& a : s.atoms)
    if (a.seqid == seqid) c += a.position, ++n;
  EXPECT_GT(n, 0);
  return c / float(std::max(n, 1));
}

}  // namespace

TEST(RenderReal, LysozymeDifferenceIsMostSaturatedAroundResidue66) {
  const PairScene scene = load_pair_scene(lysozyme_pair("render_real_2lzt"));
  ASSERT_EQ(scene.structures.size(), 2u);
  const ComparativeView view = build_comparative_view(scene, {});  // d_phi, opacity from g
  const Structure& target = scene.structures[1];
  const Vec3 r66 = centroid_of_residue(target, 66);
  SnapshotOptions o;
  o.width = 640, o.height = 480;
  o.style.specular = 0;  // shading then keeps each pixel's saturation
  o.style.show_overlay = false;
  o.direction = r66 - view.centre;  // look at residue 66 from outside
  const Snapshot s = render_snapshots(view, o).at(0);
  const std::string look = test::scratch_dir("render_real_2lzt_png");  // the pictures, for a look
  write_png(look + "/2lzt_d_phi.png", s.image);
  const Rgba bg = to_rgba(o.style.background);
  EXPECT_GT(surface_pixels(s.image, bg), std::size_t(0.15 * 640 * 480));  // not blank

  // Which pixels show the surface around residue 66: the same view with the vertices within
  // 5 Å of one of its atoms painted green and the rest white (the depth test does the rest).
  ComparativeView mask = view;
  std::size_t marked = 0;
  for (std::size_t v = 0; v < scene.mesh.positions.size(); ++v) {
    bool near = false;
    for (const Atom& a : target.atoms) near |= a.seqid == 66 && norm(a.position - scene.mesh.positions[v]) < 5.0f;
    mask.surface.colours[v] = near ? Colour{0, 1, 0, 1} : Colour{1, 1, 1, 1};
    marked += near;
  }
  ASSERT_GT(marked, 50u);
  const Image region = render_snapshots(mask, o).at(0).image;
  write_png(look + "/2lzt_residue66.png", region);
  double in = 0, out = 0;
  std::size_t n_in = 0, n_out = 0;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const Rgba c = s.image.at(x, y);
      if (c == bg) continue;
      const Rgba m = region.at(x, y);
      if (saturation(m) > 0.5f && hue_distance(hue(m), 120) < 10)
        in += saturation(c), ++n_in;
      else if (saturation(m) < 0.05f)
        out += saturation(c), ++n_out;
    }
  ASSERT_GT(n_in, 300u);
  in /= double(n_in), out /= double(n_out);
  EXPECT_GT(in, 2 * out) << "around residue 66 " << in << ", elsewhere " << out;
  // The most saturated 24 × 24 window of the picture shows the surface around residue 66.
  const int w = 24;
  double best = -1;
  int bx = 0, by = 0;
  for (int y0 = 0; y0 + w <= 480; y0 += 4)
    for (int x0 = 0; x0 + w <= 640; x0 += 4) {
      double sum = 0;
      int n = 0;
      for (int y = y0; y < y0 + w; ++y)
        for (int x = x0; x < x0 + w; ++x) {
          const Rgba c = s.image.at(x, y);
          if (!(c == bg)) sum += saturation(c), ++n;
        }
      if (n > w * w / 2 && sum / n > best) best = sum / n, bx = x0 + w / 2, by = y0 + w / 2;
    }
  const Rgba at_best = region.at(bx, by);
  EXPECT_TRUE(saturation(at_best) > 0.5f && hue_distance(hue(at_best), 120) < 10)
      << "the most saturated window (" << bx << "," << by << ", mean saturation " << best
      << ") is not on the surface around residue 66";
}

TEST(RenderReal, BothBackbonesAreDrawnInTheTargetFrame) {
  // CALB: the MD frame's coordinates are in its box frame, so the crystal (source) only
  // overlays it after the alignment from result.json. With the surface hidden, the projected CA
  // atoms of each structure must land on its own tube colour.
  const PairScene scene = load_pair_scene(calb_pair("render_real_calb_tubes_pair"));
  ASSERT_EQ(scene.structures.size(), 2u);
  ComparativeViewOptions vo;
  vo.attribute = Attribute::G;
  const ComparativeView view = build_comparative_view(scene, vo);
  ASSERT_GT(view.tubes.triangles.size(), 1000u);
  SnapshotOptions o;
  o.width = 640, o.height = 480;
  o.style.show_surface = false;
  o.style.show_overlay = false;
  o.style.specular = 0;
  const Snapshot s = render_snapshots(view, o).at(0);
  write_png(test::scratch_dir("render_real_calb_tubes") + "/calb_tubes.png", s.image);  // for a look
  for (int k = 0; k < 2; ++k) {
    const float want = to_hsv(k == 0 ? vo.source_tube : vo.target_tube).h;
    int hits = 0, total = 0;
    for (const Atom& a : scene.structures[std::size_t(k)].atoms) {
      if (a.name != "CA") continue;
      const auto p = s.camera.project(a.position, 640, 480);
      ++total;
      const Rgba c = s.image.at(int(p[0]), int(p[1]));
      hits += saturation(c) > 0.3f && hue_distance(hue(c), want) < 12;
    }
    EXPECT_GT(total, 300);
    // The other tube and other parts of the chain hide some atoms; most must show.
    EXPECT_GT(hits, total / 2) << (k == 0 ? "source" : "target") << ": " << hits << " of " << total;
  }
}

TEST(RenderReal, CalbThroughTheCommandLine) {
  const std::string dir = calb_pair("render_real_calb_cli_pair");
  const std::string out = test::scratch_dir("render_real_calb_cli");
  const std::string png = out + "/calb.png";
  auto r = test::run({test::surfdiff_binary(), "render", dir, "-o", png, "--size", "480x360"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("g,"), std::string::npos) << r.out;  // no potential: g is shown
  const Image a = read_png(png);
  ASSERT_EQ(a.width, 480);
  ASSERT_EQ(a.height, 360);
  const Rgba bg = to_rgba(SceneStyle{}.background);
  EXPECT_GT(surface_pixels(a, bg), std::size_t(0.15 * 480 * 360));
  float most = 0;
  std::size_t pale = 0;
  for (int y = 0; y < 360; ++y)
    for (int x = 0; x < 400; ++x) {  // left of the colour bar
      const Rgba c = a.at(x, y);
      if (c == bg) continue;
      most = std::max(most, saturation(c));
      pale += saturation(c) < 0.15f;
    }
  EXPECT_GT(most, 0.8f);   // strongly deformed patches
  EXPECT_GT(pale, 2000u);  // and well comparable ones
  // Deterministic: the same command writes the same bytes.
  const std::string again = out + "/again.png";
  ASSERT_EQ(test::run({test::surfdiff_binary(), "render", dir, "-o", again, "--size", "480x360"}).exit_code, 0);
  EXPECT_EQ(test::read_file(png), test::read_file(again));
  // A turntable of three views, into a directory that does not exist yet.
  r = test::run({test::surfdiff_binary(), "render", dir, "-o", out + "/turns/turn.png", "--size", "160x120", "--turntable", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Image t0 = read_png(out + "/turns/turn_000.png"), t1 = read_png(out + "/turns/turn_001.png"),
              t2 = read_png(out + "/turns/turn_002.png");
  EXPECT_EQ(t0.width, 160);
  EXPECT_NE(t0.pixels, t1.pixels);
  EXPECT_NE(t1.pixels, t2.pixels);
  EXPECT_FALSE(test::file_exists(out + "/turns/turn_003.png"));
}

TEST(RenderReal, CommandLineErrorsNameTheOptionOrFile) {
  const std::string dir = calb_pair("render_real_errors_pair");
  const std::string out = test::scratch_dir("render_real_errors");
  struct Case {
    std::vector<std::string> args;
    const char* expect;
  } cases[] = {
      {{dir, "--attribute", "d_phi"}, "--attribute"},  // CALB was run without a potential
      {{dir, "--attribute", "colour"}, "--attribute"},
      {{dir, "--size", "0x10"}, "--size"},
      {{dir, "--view", "0,0,0"}, "--view"},
      {{dir, "--range", "3,1"}, "--range"},
      {{dir, "--unmapped", "purple"}, "--unmapped"},
      {{out + "/no_such_dir"}, "no_such_dir"},
      {{out}, "result.json"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv{test::surfdiff_binary(), "render"};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    argv.insert(argv.end(), {"-o", out + "/x.png"});
    const auto r = test::run(argv);
    EXPECT_EQ(r.exit_code, 1) << c.expect << ": " << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "one-line message: " << r.out;
    EXPECT_FALSE(test::file_exists(out + "/x.png"));
  }
}
