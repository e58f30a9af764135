// The live viewer (SPEC §11): the thread-safe live matrix, the viewer node on a hand-made flow
// graph, pair_options_from_json against pair_options_json, `surfdiff ensemble --view` under a
// virtual display (xvfb-run -a) on three real zinc fingers, and a pair computed on demand by
// `surfdiff view DIR --open I,J` that matches the ensemble's own G.csv cell and, through the stage
// graph, compare_pair's result bit for bit, and the matrix the viewers open on (not D_phi when
// the run had no potential; "no potential" instead of crosses).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "graph/pair_graph.hpp"
#include "graph/pair_output.hpp"
#include "graph/viewer_node.hpp"
#include "nodes/error.hpp"
#include "opencl/context.hpp"
#include "render/absent_descriptors.hpp"
#include "render/matrix_csv.hpp"
#include "render/matrix_plot.hpp"
#include "render/viewer_ensemble.hpp"
#include "render/png_io.hpp"
#include "test_support.hpp"

using namespace surfdiff;
using namespace surfdiff::render;
namespace fs = std::filesystem;

namespace {

bool have(const std::string& program) {
  return test::run({"sh", "-c", "command -v " + program + " >/dev/null"}).exit_code == 0;
}

const std::vector<std::string> kFingers = {"zinc_fingers/1zaa1.pdb", "zinc_fingers/1zaa2.pdb", "zinc_fingers/1zaa3.pdb"};

// An ensemble of the three fingers without stored pairs (computed once per test program).
const std::string& plain_ensemble() {
  static const std::string dir = [] {
    const std::string d = test::scratch_dir("viewer_live_plain") + "/ens";
    std::vector<std::string> argv{test::surfdiff_binary(), "ensemble"};
    for (const auto& f : kFingers) argv.push_back(test::data(f));
    for (const char* x : {"-o", d.c_str(), "--spacing", "1.5", "-q"}) argv.push_back(x);
    const auto r = test::run(argv);
    EXPECT_EQ(r.exit_code, 0) << r.out;
    return d;
  }();
  return dir;
}

}  // namespace

TEST(LiveMatrix, SetAndSnapshotFromSeveralThreads) {
  const std::size_t n = 12;
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < n; ++i) labels.push_back("m" + std::to_string(i));
  LiveMatrix live(labels, {"D_phi", "G"});
  EXPECT_EQ(live.version(), 0u);
  std::atomic<bool> done{false};
  std::atomic<int> bad{0}, snapshots{0};
  std::thread reader([&] {
    while (!done) {
      // Both descriptors of a cell come from one set(): present together, with matching values.
      const std::vector<DescriptorMatrix> all = live.snapshot();
      for (std::size_t c = 0; c < n * n; ++c) {
        const double a = all[0].values[c], g = all[1].values[c];
        if (std::isnan(a) != std::isnan(g) || (!std::isnan(a) && (a != double(c) || g != -double(c)))) ++bad;
      }
      ++snapshots;
    }
  });
  std::vector<std::thread> writers;
  for (std::size_t w = 0; w < 4; ++w)
    writers.emplace_back([&, w] {
      // Start once the reader is reading: on a loaded machine it might otherwise first run
      // after the writers are done (seen under ASan), and read nothing while they write.
      while (snapshots.load() == 0) std::this_thread::yield();
      for (std::size_t c = w; c < n * n; c += 4) live.set(c / n, c % n, {double(c), -double(c)});
    });
  for (auto& t : writers) t.join();
  done = true;
  reader.join();
  EXPECT_EQ(bad.load(), 0);
  EXPECT_EQ(live.filled(), n * n);
  EXPECT_GE(live.version(), n * n);
  const DescriptorMatrix g = live.snapshot(1);
  EXPECT_EQ(g.name, "G");
  EXPECT_EQ(g.labels, labels);
  EXPECT_EQ(g.at(3, 5), -double(3 * n + 5));
  live.set(3, 5, {1.0, 2.0});  // a second set replaces, counts once
  EXPECT_EQ(live.filled(), n * n);
  EXPECT_EQ(live.snapshot(0).at(3, 5), 1.0);
  EXPECT_FALSE(live.finished());
  live.finish("done");
  EXPECT_TRUE(live.finished());
  EXPECT_EQ(live.status(), "done");
  EXPECT_THROW(live.set(n, 0, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(live.set(0, 0, {1.0}), std::invalid_argument);
  EXPECT_THROW(live.snapshot(2), std::invalid_argument);
  EXPECT_THROW(LiveMatrix({}, {"G"}), std::invalid_argument);
}

TEST(ViewerNode, FillsTheLiveMatrixOnAHandMadeGraph) {
  std::vector<Structure> members(3);
  members[0].label = "a", members[1].label = "b", members[2].label = "c";
  auto live = make_live_matrix(members);
  ASSERT_EQ(live->descriptors(), PairRecord::descriptor_names());
  tbb::flow::graph g;
  tbb::flow::broadcast_node<PairRecord> finished(g);
  auto node = make_viewer_node(g, live);
  tbb::flow::make_edge(finished, *node);
  for (std::size_t s = 0; s < 3; ++s)
    for (std::size_t t = 0; t < 3; ++t) {
      PairRecord r;
      r.source = s, r.target = t;
      r.ok = !(s == 2 && t == 0);
      r.set("G", 10.0 * double(s) + double(t)), r.set("RMSD", 0.5 * double(s + t));
      r.set("D_phi", double(s) - double(t));
      if (!r.ok) r.error = "failed on purpose";
      finished.try_put(r);
    }
  PairRecord outside;
  outside.source = 7, outside.ok = true;
  finished.try_put(outside);  // ignored
  g.wait_for_all();
  EXPECT_EQ(live->filled(), 9u);
  const auto& names = PairRecord::descriptor_names();
  const std::size_t kG = std::find(names.begin(), names.end(), "G") - names.begin();
  const std::size_t kR = std::find(names.begin(), names.end(), "RMSD") - names.begin();
  const DescriptorMatrix G = live->snapshot(kG), R = live->snapshot(kR);
  EXPECT_EQ(G.at(1, 2), 12.0);
  EXPECT_EQ(G.at(0, 0), 0.0);
  EXPECT_EQ(R.at(2, 1), 1.5);
  EXPECT_TRUE(std::isnan(G.at(2, 0)));  // the failed pair
  EXPECT_EQ(live->status(), "9 pairs finished");
}

TEST(PairOptionsJson, RoundTrips) {
  PairOptions o;
  o.density.spacing = 1.25f, o.density.iso = 0.4f, o.density.radius_scale = 1.1f, o.density.cutoff_sigma = 3.5f;
  o.density.padding_voxels = 7.0f, o.density.include_hydrogens = true;
  o.structure.keep_waters = true, o.structure.keep_hetero = false, o.structure.chains = "A,B";
  o.regularisation.iterations = 7, o.regularisation.tension = 0.3f, o.regularisation.rigidity = 0.2f;
  o.regularisation.force_scale = 0.9f, o.regularisation.external_weight = 0.6f, o.regularisation.projection_steps = 4;
  o.align = false, o.alignment.atoms = AlignmentAtoms::CA;
  o.gvf.iterations = 80, o.gvf.dt = 0.125f, o.gvf.tolerance = 1e-4f;
  o.mapping.initial_step = 0.2f, o.mapping.freeze_step = 0.02f, o.mapping.max_iterations = 900;
  o.refinement.max_level = 1, o.refinement.max_edge = 1.5f, o.unmapped.tolerance = 0.1f;
  o.potential.kind = PotentialOptions::Kind::Dx, o.potential.dx_source = "s.dx", o.potential.dx_target = "t.dx";
  const nlohmann::json j = pair_options_json(o);
  const PairOptions back = pair_options_from_json(j, "test");
  EXPECT_EQ(pair_options_json(back), j);
  EXPECT_EQ(back.density.spacing, 1.25f);
  EXPECT_EQ(back.alignment.atoms, AlignmentAtoms::CA);
  EXPECT_EQ(back.potential.kind, PotentialOptions::Kind::Dx);
  EXPECT_EQ(back.potential.dx_target, "t.dx");
  EXPECT_EQ(back.regularisation.iso, 0.4f);
  EXPECT_EQ(back.mapping.iso, 0.4f);
  EXPECT_EQ(pair_options_json(pair_options_from_json(pair_options_json(PairOptions{}), "test")),
            pair_options_json(PairOptions{}));
  nlohmann::json bad = j;
  bad["density"]["spacing"] = "wide";
  EXPECT_THROW(pair_options_from_json(bad, "test"), InputError);
  bad = j;
  bad["potential"]["kind"] = "magic";
  EXPECT_THROW(pair_options_from_json(bad, "test"), InputError);
  EXPECT_THROW(pair_options_from_json(nlohmann::json::array(), "test"), InputError);
}

TEST(ViewerLive, EnsembleWithViewShowsTheMatrixAndCompletes) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed";
  const std::string scratch = test::scratch_dir("viewer_live_view");
  const std::string dir = scratch + "/ens", shot = scratch + "/frame.png";
  std::vector<std::string> argv{"xvfb-run", "-a", test::surfdiff_binary(), "ensemble"};
  for (const auto& f : kFingers) argv.push_back(test::data(f));
  for (const char* x : {"-o", dir.c_str(), "--spacing", "1.5", "-q", "--view", "--view-frames", "5", "--screenshot",
                        shot.c_str()})
    argv.push_back(x);
  const auto r = test::run(argv);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Image im = read_png(shot);
  ASSERT_EQ(im.width, 1280);
  ASSERT_EQ(im.height, 800);
  // The matrix window: the plot's white background and labels, below the control panel.
  int white = 0;
  for (int y = 400; y < 800; ++y)
    for (int x = 0; x < 700; ++x) {
      const Rgba& c = im.at(x, y);
      white += c.r == 255 && c.g == 255 && c.b == 255;
    }
  EXPECT_GT(white, 5000);
  // The run went on to the end without the window: every cell of every matrix is present.
  for (const std::string name : {"G", "RMSD", "unmapped_fraction"}) {
    const DescriptorMatrix m = read_matrix_csv(dir + "/" + name + ".csv");
    ASSERT_EQ(m.size(), 3u);
    for (double v : m.values) EXPECT_TRUE(std::isfinite(v)) << name;
  }
  std::ifstream in(dir + "/summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_TRUE(s["pairs"]["complete"].get<bool>());
  EXPECT_FALSE(fs::exists(dir + "/pairs"));
}

TEST(ViewerLive, OpenComputesAMissingPairOnDemand) {
  if (!have("xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed";
  const std::string& dir = plain_ensemble();
  ASSERT_FALSE(fs::exists(dir + "/pairs/0_1"));
  const auto r = test::run({"xvfb-run", "-a", test::surfdiff_binary(), "view", dir, "--open", "0,1", "--frames", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("computed 1zaa1 -> 1zaa2"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(dir + "/pairs/0_1/result.json")) << r.out;
  ASSERT_TRUE(fs::exists(dir + "/pairs/0_1/mapped.ply"));
  std::ifstream in(dir + "/pairs/0_1/result.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const double g = j["descriptors"]["G"].get<double>();
  const double expected = read_matrix_csv(dir + "/G.csv").at(0, 1);
  EXPECT_NEAR(g, expected, 1e-6 * std::fabs(expected)) << "on-demand G " << g << " vs G.csv " << expected;
  // A second open finds it on disk.
  const auto again = test::run({"xvfb-run", "-a", test::surfdiff_binary(), "view", dir, "--open", "0,1", "--frames", "1"});
  EXPECT_NE(again.out.find("opened 1zaa1 -> 1zaa2"), std::string::npos) << again.out;
}

namespace {

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

// The on-demand pair runs through the stage graph (compare_on_stage_graph): the same bytes as
// compare_pair on members prepared directly, in memory and in the files the viewer opens.
TEST(ViewerNode, OnDemandPairThroughTheStageGraphEqualsComparePairBitForBit) {
  const std::string& dir = plain_ensemble();
  std::ifstream header_in(dir + "/journal.jsonl");
  std::string header;
  std::getline(header_in, header);
  const PairOptions o = pair_options_from_json(nlohmann::json::parse(header)["parameters"], "journal header");
  auto ctx = ocl::Context::create("auto");
  const Structure s = read_structures(test::data(kFingers[1])).at(0);
  const Structure t = read_structures(test::data(kFingers[2])).at(0);
  const PairResult direct = compare_pair(prepare_member(s, o, "", ctx.get()), prepare_member(t, o, "", ctx.get()), o,
                                         ctx.get(), false);
  const PairResult staged = compare_on_stage_graph({s, t}, {0, 1}, o, ctx);
  ASSERT_EQ(staged.mapped.positions.size(), direct.mapped.positions.size());
  EXPECT_EQ(std::memcmp(staged.mapped.positions.data(), direct.mapped.positions.data(),
                        direct.mapped.positions.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(&staged.global.G, &direct.global.G, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&staged.global.RMSD, &direct.global.RMSD, sizeof(double)), 0);

  const std::string reference = test::scratch_dir("viewer_live_direct_pair");
  write_pair_outputs(reference, direct, o, ctx->device().name);
  const std::string on_demand = compute_ensemble_pair(dir, 1, 2, ctx.get());
  EXPECT_EQ(on_demand, dir + "/pairs/1_2");
  const std::string ply = file_bytes(on_demand + "/mapped.ply");
  EXPECT_FALSE(ply.empty());
  EXPECT_TRUE(ply == file_bytes(reference + "/mapped.ply")) << "mapped.ply differs";
  const auto descriptors = [](const std::string& d) {
    std::ifstream in(d + "/result.json");
    return nlohmann::json::parse(in)["descriptors"];
  };
  EXPECT_EQ(descriptors(on_demand), descriptors(reference));
  EXPECT_THROW(compute_ensemble_pair(dir, 1, 2, nullptr), InputError);
}

TEST(AbsentDescriptors, ARunWithoutAPotentialOpensOnGAndSaysNoPotential) {
  // The three fingers ran without a potential: D_phi.csv and D_sign.csv hold no value at all.
  std::vector<std::string> names;
  std::vector<std::optional<DescriptorMatrix>> matrices;
  for (const std::string& f : ensemble_matrix_files(plain_ensemble())) {
    names.push_back(fs::path(f).filename().string());
    matrices.emplace_back(read_matrix_csv(f));
  }
  const std::vector<bool> absent = absent_descriptors(matrices);
  auto is_absent = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name;
    return it != names.end() && absent[std::size_t(it - names.begin())];
  };
  EXPECT_TRUE(is_absent("D_phi.csv"));
  EXPECT_TRUE(is_absent("D_sign.csv"));
  EXPECT_FALSE(is_absent("G.csv"));
  EXPECT_FALSE(is_absent("RMSD.csv"));
  EXPECT_EQ(names[initial_matrix(names, absent)], "G.csv");
  // Its plot draws no crossed-out cells (those mean failed pairs) but says why it is empty.
  const auto d_phi = std::find(names.begin(), names.end(), "D_phi.csv") - names.begin();
  MatrixPlotOptions po;
  const MatrixPlot crossed = plot_matrix(*matrices[std::size_t(d_phi)], po);
  po.absent_text = kAbsentText;
  const MatrixPlot plain = plot_matrix(*matrices[std::size_t(d_phi)], po);
  auto marks = [](const Image& im) {
    int n = 0;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x) n += im.at(x, y) == Rgba{150, 150, 150, 255};
    return n;
  };
  EXPECT_GT(marks(crossed.image), 50);
  EXPECT_EQ(marks(plain.image), 0);
  write_png(test::scratch_dir("absent_d_phi") + "/d_phi.png", plain.image);  // for a look
}

TEST(AbsentDescriptors, TheLiveMatrixSwitchesToGOnceCellsShowThereIsNoPotential) {
  LiveMatrix live({"a", "b"}, {"D_phi", "D_sign", "G"});
  auto state = [&] {
    std::vector<std::optional<DescriptorMatrix>> m;
    for (DescriptorMatrix& d : live.snapshot()) m.emplace_back(std::move(d));
    return absent_descriptors(m);
  };
  const std::vector<std::string> names = live.descriptors();
  EXPECT_EQ(names[initial_matrix(names, state())], "D_phi");  // nothing known yet
  const double nan = std::nan("");
  live.set(1, 0, {nan, nan, nan});  // a failed pair tells nothing
  EXPECT_EQ(names[initial_matrix(names, state())], "D_phi");
  live.set(0, 1, {nan, nan, 0.9});  // computed, no potential
  EXPECT_EQ(state(), (std::vector<bool>{true, true, false}));
  EXPECT_EQ(names[initial_matrix(names, state())], "G");
  LiveMatrix with({"a", "b"}, {"D_phi", "D_sign", "G"});
  with.set(0, 1, {0.5, 0.1, 0.9});
  std::vector<std::optional<DescriptorMatrix>> m;
  for (DescriptorMatrix& d : with.snapshot()) m.emplace_back(std::move(d));
  EXPECT_EQ(names[initial_matrix(names, absent_descriptors(m))], "D_phi");
}
