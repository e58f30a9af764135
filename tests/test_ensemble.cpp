// The ensemble engine: matrices, determinism, the member cache, resume after SIGKILL, inputs.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "graph/journal.hpp"
#include "graph/matrix_output.hpp"
#include "test_support.hpp"

using namespace surfdiff;
namespace fs = std::filesystem;

namespace {

struct Matrix {
  std::vector<std::string> labels;
  std::vector<std::vector<double>> m;
};
Matrix read(const std::string& path) {
  Matrix x;
  read_matrix_csv(path, x.labels, x.m);
  return x;
}
nlohmann::json summary(const std::string& dir) { return nlohmann::json::parse(test::read_file(dir + "/summary.json")); }

std::vector<std::string> ensemble(const std::string& dir, std::vector<std::string> inputs, std::vector<std::string> extra) {
  std::vector<std::string> argv = {test::surfdiff_binary(), "ensemble"};
  argv.insert(argv.end(), inputs.begin(), inputs.end());
  argv.insert(argv.end(), {"-o", dir});
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

// Spearman rank correlation.
double spearman(std::vector<double> a, std::vector<double> b) {
  auto ranks = [](const std::vector<double>& v) {
    std::vector<std::size_t> idx(v.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](std::size_t x, std::size_t y) { return v[x] < v[y]; });
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < idx.size();) {
      std::size_t j = i;
      while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
      for (std::size_t k = i; k <= j; ++k) r[idx[k]] = 0.5 * double(i + j);
      i = j + 1;
    }
    return r;
  };
  const auto ra = ranks(a), rb = ranks(b);
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) ma += ra[i], mb += rb[i];
  ma /= double(ra.size()), mb /= double(rb.size());
  double num = 0, da = 0, db = 0;
  for (std::size_t i = 0; i < ra.size(); ++i)
    num += (ra[i] - ma) * (rb[i] - mb), da += (ra[i] - ma) * (ra[i] - ma), db += (rb[i] - mb) * (rb[i] - mb);
  return num / std::sqrt(da * db);
}

const std::vector<std::string> kFast = {"--spacing", "1.5", "--quiet"};

}  // namespace

TEST(Ensemble, ZincFingerMatrixIsCompleteAndMatchesSinglePairRuns) {
  const std::string dir = test::scratch_dir("ens_zf") + "/out";
  const auto r = test::run(ensemble(dir, {test::data("zinc_fingers")}, kFast));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Matrix g = read(dir + "/G.csv");
  ASSERT_EQ(g.labels.size(), 15u);
  for (std::size_t i = 0; i < 15; ++i)
    for (std::size_t j = 0; j < 15; ++j) {
      ASSERT_TRUE(std::isfinite(g.m[i][j])) << i << "," << j;
      if (i == j) EXPECT_EQ(g.m[i][j], 0.0) << g.labels[i];  // 0 by definition, not float noise
      else EXPECT_GT(g.m[i][j], 0.1) << g.labels[i] << " " << g.labels[j];
    }
  const auto s = summary(dir);
  EXPECT_EQ(s["pairs"]["computed"].get<int>(), 225);
  EXPECT_EQ(s["pairs"]["failed"].get<int>(), 0);
  // Every member's density and mesh was computed exactly once.
  for (const auto& c : s["member_computations"]) EXPECT_EQ(c.get<int>(), 1);
  // The 15 diagonal pairs were not computed (no phase time), every other pair was.
  std::istringstream journal(test::read_file(dir + "/journal.jsonl"));
  std::size_t self_pairs = 0;
  for (std::string line; std::getline(journal, line);) {
    const auto rec = nlohmann::json::parse(line);
    if (!rec.contains("source")) continue;  // the header
    const bool self = rec["source"] == rec["target"];
    self_pairs += self;
    if (self) EXPECT_EQ(rec["t_sum"].get<double>(), 0.0) << line;
    else EXPECT_GT(rec["t_sum"].get<double>(), 0.0) << line;
  }
  EXPECT_EQ(self_pairs, 15u);
  // At most max_in_flight pairs between the limiter and the journal.
  EXPECT_LE(s["peak_in_flight"].get<int>(), s["max_in_flight"].get<int>());
  // The same numbers as 'surfdiff pair' one pair at a time.
  const Matrix rmsd = read(dir + "/RMSD.csv");
  const Matrix gall = read(dir + "/G_all.csv");
  for (auto [i, j] : {std::pair{0, 1}, std::pair{5, 6}, std::pair{14, 3}, std::pair{9, 9}}) {
    const std::string pd = test::scratch_dir("ens_zf_pair") + "/p";
    const auto pr = test::run({test::surfdiff_binary(), "pair", test::data("zinc_fingers/" + g.labels[i] + ".pdb"),
                               test::data("zinc_fingers/" + g.labels[j] + ".pdb"), "-o", pd, "--spacing", "1.5"});
    ASSERT_EQ(pr.exit_code, 0) << pr.out;
    const auto j2 = nlohmann::json::parse(test::read_file(pd + "/result.json"));
    if (i == j) {
      // 'pair' still maps the member onto itself: float noise within the bound, where the
      // ensemble writes the 0 the definition gives.
      EXPECT_LT(j2["descriptors"]["G"].get<double>(), 0.05 * 1.5);
      EXPECT_EQ(rmsd.m[i][j], 0.0);
      EXPECT_EQ(gall.m[i][j], 0.0);
      continue;
    }
    EXPECT_NEAR(g.m[i][j], j2["descriptors"]["G"].get<double>(), 1e-7 * (1 + g.m[i][j]));
    EXPECT_NEAR(gall.m[i][j], j2["descriptors"]["G_all"].get<double>(), 1e-7 * (1 + gall.m[i][j]));
    EXPECT_NEAR(rmsd.m[i][j], j2["descriptors"]["RMSD"].get<double>(), 1e-7);
  }
}

TEST(Ensemble, ThreadCountDoesNotChangeTheMatrices) {
  const std::string base = test::scratch_dir("ens_threads");
  const std::vector<std::string> members = {test::data("zinc_fingers/1ard.pdb"), test::data("zinc_fingers/1znf.pdb"),
                                            test::data("zinc_fingers/2drp1.pdb"), test::data("zinc_fingers/1zaa1.pdb"),
                                            test::data("zinc_fingers/5znf.pdb")};
  std::vector<std::string> outs;
  for (const char* t : {"1", "2", "2"}) {
    const std::string dir = base + "/t" + t + "_" + std::to_string(outs.size());
    std::vector<std::string> extra = kFast;
    extra.insert(extra.end(), {"--threads", t});
    const auto r = test::run(ensemble(dir, members, extra));
    ASSERT_EQ(r.exit_code, 0) << r.out;
    outs.push_back(dir);
  }
  for (const char* name : {"G.csv", "G_all.csv", "RMSD.csv", "unmapped_fraction.csv", "G_sym.csv"})
    for (std::size_t k = 1; k < outs.size(); ++k)
      EXPECT_EQ(test::read_file(outs[0] + "/" + name), test::read_file(outs[k] + "/" + name)) << name;
}

TEST(Ensemble, ResumeAfterSigkillGivesTheSameMatricesWithoutRecomputing) {
  const std::string base = test::scratch_dir("ens_resume");
  const std::vector<std::string> inputs = {test::data("zinc_fingers")};
  const std::string whole = base + "/whole", cut = base + "/cut";
  ASSERT_EQ(test::run(ensemble(whole, inputs, kFast)).exit_code, 0);

  // Start the same run and SIGKILL it once about half of the pairs are in the journal.
  std::vector<std::string> argv = ensemble(cut, inputs, kFast);
  pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1), dup2(devnull, 2);
    execv(args[0], args.data());
    _exit(127);
  }
  std::size_t lines = 0;
  for (int wait = 0; wait < 6000 && lines < 1 + 225 / 2; ++wait) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const std::string j = test::read_file(cut + "/journal.jsonl");
    lines = std::size_t(std::count(j.begin(), j.end(), '\n'));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_FALSE(test::file_exists(cut + "/G.csv"));  // matrices are written only at the end
  const std::string before = test::read_file(cut + "/journal.jsonl");
  const std::size_t finished_before = std::size_t(std::count(before.begin(), before.end(), '\n')) - 1;
  ASSERT_GT(finished_before, 50u);
  ASSERT_LT(finished_before, 225u);

  std::vector<std::string> extra = kFast;
  extra.push_back("--resume");
  const auto r = test::run(ensemble(cut, inputs, extra));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto s = summary(cut);
  EXPECT_EQ(s["pairs"]["resumed"].get<std::size_t>(), finished_before);
  EXPECT_EQ(s["pairs"]["computed"].get<std::size_t>(), 225 - finished_before);
  // No pair appears twice in the journal: nothing finished was recomputed.
  std::istringstream journal(test::read_file(cut + "/journal.jsonl"));
  std::string line;
  std::getline(journal, line);
  std::set<std::pair<int, int>> seen;
  while (std::getline(journal, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_TRUE(seen.insert({j["source"].get<int>(), j["target"].get<int>()}).second) << line;
  }
  EXPECT_EQ(seen.size(), 225u);
  for (const char* name : {"G.csv", "RMSD.csv", "G_all.csv", "unmapped_fraction.csv"})
    EXPECT_EQ(test::read_file(whole + "/" + name), test::read_file(cut + "/" + name)) << name;
}

TEST(Ensemble, AdenylateKinaseTransitionIsBanded) {
  const std::string dir = test::scratch_dir("ens_adk") + "/out";
  const auto r = test::run(ensemble(dir, {test::data("adk/adk_dims.dcd")},
                                    {"--topology", test::data("adk/adk_closed.pdb"), "--frames", "::7",
                                     "--spacing", "2.0", "--quiet", "--memory-budget", "400"}));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Matrix g = read(dir + "/G.csv");
  ASSERT_EQ(g.labels.size(), 14u);
  EXPECT_EQ(g.labels[1], "adk_dims#7");
  std::vector<double> gap, value;
  for (std::size_t i = 0; i < 14; ++i)
    for (std::size_t j = 0; j < 14; ++j)
      if (i != j) gap.push_back(double(i > j ? i - j : j - i)), value.push_back(g.m[i][j]);
  const double rho = spearman(gap, value);
  const auto s = summary(dir);
  std::printf("adk DCD ::7 (14 frames) at 2.0 A: Spearman(|i-j|, G) = %.3f; %.2f pairs/s, peak RSS %.0f MB (budget 400)\n",
              rho, s["pairs_per_s"].get<double>(), s["peak_rss_mb"].get<double>());
  EXPECT_GT(rho, 0.8);
#ifndef __SANITIZE_ADDRESS__
  EXPECT_LT(s["peak_rss_mb"].get<double>(), 400.0);
#else
  // Under AddressSanitizer (scripts/test-sanitized) the RSS also holds the shadow memory, the
  // redzones and the freed-memory quarantine (700+ MB here), which the budget cannot account
  // for; the budget is checked by the normal build.
#endif
}

TEST(Ensemble, InputsListsDirectoriesModelsAndTrajectories) {
  const std::string base = test::scratch_dir("ens_inputs");
  test::write_file(base + "/members.txt", "# three zinc fingers\n" + test::data("zinc_fingers/1ard.pdb") + "\n\n" +
                                              test::data("zinc_fingers/1znf.pdb") + "\n" + test::data("zinc_fingers/5znf.pdb") + "\n");
  auto r = test::run(ensemble(base + "/list", {base + "/members.txt"}, kFast));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(read(base + "/list/G.csv").labels, (std::vector<std::string>{"1ard", "1znf", "5znf"}));
  // A multi-model NMR file against its first model.
  r = test::run(ensemble(base + "/nmr", {test::data("nmr_ensembles/pdb2k39_truncated.pdb")},
                         {"--spacing", "1.5", "--quiet", "--pairs", "against=0"}));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Matrix nmr = read(base + "/nmr/G.csv");
  ASSERT_EQ(nmr.labels.size(), 3u);
  EXPECT_TRUE(std::isfinite(nmr.m[1][0]) && std::isfinite(nmr.m[2][0]));
  EXPECT_FALSE(std::isfinite(nmr.m[0][1]));  // only the pairs against member 0
  // An XTC trajectory, every 50th frame.
  r = test::run(ensemble(base + "/xtc", {test::data("md_trajectories/1m40_100frames.xtc")},
                         {"--topology", test::data("md_trajectories/1m40_sim.pdb"), "--frames", "::50",
                          "--spacing", "2.0", "--quiet", "--pairs", "upper"}));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Matrix xtc = read(base + "/xtc/G.csv");
  EXPECT_EQ(xtc.labels, (std::vector<std::string>{"1m40_100frames#0", "1m40_100frames#50", "1m40_100frames#100"}));
  EXPECT_TRUE(std::isfinite(xtc.m[0][2]));
}

// --resume against a journal of other parameters or members says which differ, old -> new.
TEST(Ensemble, ResumeRefusesOtherParametersNamingThem) {
  const std::string dir = test::scratch_dir("ens_resume_diff") + "/out";
  const std::string a = test::data("zinc_fingers/1znf.pdb"), b = test::data("zinc_fingers/1zaa1.pdb");
  ASSERT_EQ(test::run(ensemble(dir, {a, b}, kFast)).exit_code, 0);
  const std::string journal = test::read_file(dir + "/journal.jsonl");
  auto r = test::run(ensemble(dir, {a, b}, {"--spacing", "2.0", "--gvf-iterations", "40", "--quiet", "--resume"}));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("written with other parameters (density.spacing 1.5 -> 2.0; gvf.iterations 50 -> 40)"),
            std::string::npos)
      << r.out;
  r = test::run(ensemble(dir, {a, test::data("zinc_fingers/5znf.pdb")}, {"--spacing", "1.5", "--quiet", "--resume"}));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("written for other members (members[1].label \"1zaa1\" -> \"5znf\"; members[1].path \"" + b +
                       "\" -> \"" + test::data("zinc_fingers/5znf.pdb") + "\")"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(test::read_file(dir + "/journal.jsonl"), journal) << "a refused resume left the journal as it was";
}

TEST(Ensemble, BadInputAndFailingMembers) {
  const std::string base = test::scratch_dir("ens_bad");
  // A member that cannot be aligned fails its pairs; the rest completes.
  test::write_file(base + "/cb_only.pdb",
                   "ATOM      1  CB  ALA A   1       0.000   0.000   0.000  1.00  0.00           C\n"
                   "ATOM      2  CB  ALA A   2       3.800   0.000   0.000  1.00  0.00           C\n"
                   "ATOM      3  CB  ALA A   3       7.600   0.000   0.000  1.00  0.00           C\nEND\n");
  auto r = test::run(ensemble(base + "/fail", {test::data("zinc_fingers/1ard.pdb"), base + "/cb_only.pdb",
                                               test::data("zinc_fingers/1znf.pdb")}, kFast));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const Matrix g = read(base + "/fail/G.csv");
  EXPECT_TRUE(std::isfinite(g.m[0][2]) && std::isfinite(g.m[2][0]));
  EXPECT_FALSE(std::isfinite(g.m[0][1]));
  const auto s = summary(base + "/fail");
  // Every pair of the member that has no backbone with another member; cb→cb is 0 by definition
  // (a member against itself is not aligned, so its missing backbone does not matter there).
  EXPECT_EQ(s["pairs"]["failed"].get<int>(), 4);
  EXPECT_EQ(g.m[1][1], 0.0);
  bool error_in_journal = test::read_file(base + "/fail/journal.jsonl").find("matched backbone atoms") != std::string::npos;
  EXPECT_TRUE(error_in_journal);

  // A topology whose atom count differs from the trajectory's.
  r = test::run(ensemble(base + "/mismatch", {test::data("adk/adk_dims.dcd")},
                         {"--topology", test::data("calb/1tca.pdb"), "--quiet"}));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("1tca.pdb"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("adk_dims.dcd"), std::string::npos) << r.out;
  // Truncated trajectories.
  for (const char* rel : {"adk/adk_dims.dcd", "md_trajectories/1m40_100frames.xtc"}) {
    const std::string full = test::read_file(test::data(rel));
    const std::string cut = base + "/cut_" + fs::path(rel).filename().string();
    test::write_file(cut, full.substr(0, full.size() / 2 + 7));
    const std::string top = std::string(rel).find("adk") != std::string::npos ? test::data("adk/adk_closed.pdb")
                                                                               : test::data("md_trajectories/1m40_sim.pdb");
    r = test::run(ensemble(base + "/trunc", {cut}, {"--topology", top, "--quiet"}));
    EXPECT_NE(r.exit_code, 0) << rel;
    EXPECT_NE(r.out.find(cut), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("truncated"), std::string::npos) << r.out;
    EXPECT_FALSE(test::file_exists(base + "/trunc/G.csv"));
  }
  // Options.
  r = test::run(ensemble(base + "/opt", {test::data("zinc_fingers")}, {"--pairs", "against=nobody", "--quiet"}));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("--pairs"), std::string::npos) << r.out;
}

TEST(Ensemble, DotDrawsEveryStageWithItsConcurrencyAndWhereItRuns) {
  const std::string dir = test::scratch_dir("ensemble_dot");
  const auto r = test::run(ensemble(dir, {test::data("zinc_fingers/1ard.pdb"), test::data("zinc_fingers/1znf.pdb")},
                                    {"--spacing", "1.5", "--quiet", "--dot", dir + "/graph.dot"}));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string dot = test::read_file(dir + "/graph.dot");
  const std::map<std::string, std::string> place = {
      {"member_cache", "host"}, {"member_input", "host"}, {"member_density", "device: "},
      {"member_surface", "host"}, {"member_regularise", "device: "}, {"member_finish", "host"},
      {"align", "host"}, {"lattice", "host"},
      {"gvf", "device: "},      {"map", "device: "},             {"refine", "device: "}, {"measure", "host"}};
  for (const auto& [stage, where] : place) {
    std::string line;
    for (const std::string& l : test::lines_of(dot))
      if (l.rfind("  " + stage + " [", 0) == 0) line = l;
    ASSERT_FALSE(line.empty()) << stage << " missing from\n" << dot;
    EXPECT_NE(line.find("concurrency "), std::string::npos) << line;
    EXPECT_NE(line.find("\\n" + where), std::string::npos) << line;
  }
  EXPECT_NE(dot.find("member_cache -> self_pairs -> align -> lattice -> gvf -> map -> refine -> measure -> record"), std::string::npos)
      << dot;
  EXPECT_NE(dot.find("member_input -> member_density -> member_surface -> member_regularise -> member_finish"),
            std::string::npos)
      << dot;
  EXPECT_NE(dot.find("member_finish -> member_cache"), std::string::npos) << dot;
  EXPECT_NE(dot.find("self_pairs -> record"), std::string::npos) << dot;
}

// Two PoCL devices (POCL_DEVICES="pthread pthread"): --device all and --device 0,1 (also through
// SURFDIFF_DEVICE) place pairs on both, and every matrix is byte-identical to one device's.
TEST(Ensemble, SeveralDevicesEachComputePairsAndGiveByteIdenticalMatrices) {
  const std::string base = test::scratch_dir("ensemble_devices");
  const std::vector<std::string> members = {test::data("zinc_fingers/1ard.pdb"), test::data("zinc_fingers/1znf.pdb"),
                                            test::data("zinc_fingers/2drp1.pdb"), test::data("zinc_fingers/5znf.pdb")};
  auto run_with = [&](const std::string& dir, std::vector<std::string> env, std::vector<std::string> extra) {
    std::vector<std::string> argv = {"env", "POCL_DEVICES=pthread pthread"};
    argv.insert(argv.end(), env.begin(), env.end());
    const auto e = ensemble(dir, members, {"--spacing", "1.5", "--quiet", "--threads", "2"});
    argv.insert(argv.end(), e.begin(), e.end());
    argv.insert(argv.end(), extra.begin(), extra.end());
    return test::run(argv);
  };
  auto r = run_with(base + "/one", {}, {"--device", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run_with(base + "/all", {}, {"--device", "all"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run_with(base + "/env", {"SURFDIFF_DEVICE=0,1"}, {});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const std::string dir : {"/all", "/env"}) {
    const nlohmann::json s = summary(base + dir);
    ASSERT_EQ(s["devices"].size(), 2u) << s.dump();
    std::size_t total = 0;
    for (const auto& d : s["devices"]) {
      EXPECT_GT(d["pairs"].get<std::size_t>(), 0u) << dir << ": every device computes pairs: " << s["devices"].dump();
      total += d["pairs"].get<std::size_t>();
    }
    EXPECT_EQ(total, 12u) << "the 12 off-diagonal pairs; a member against itself runs on no device";
    std::set<int> journal_devices;
    for (const std::string& line : test::lines_of(test::read_file(base + dir + "/journal.jsonl"))) {
      const auto j = nlohmann::json::parse(line);
      if (j.contains("source") && j["source"] != j["target"]) journal_devices.insert(j.value("device", -1));
    }
    EXPECT_EQ(journal_devices, (std::set<int>{0, 1})) << dir;
    for (const auto& f : fs::directory_iterator(base + "/one"))
      if (f.path().extension() == ".csv") {
        EXPECT_EQ(test::read_file(f.path().string()), test::read_file(base + dir + "/" + f.path().filename().string()))
            << dir << " " << f.path().filename();
      }
  }
  EXPECT_EQ(summary(base + "/one")["devices"].size(), 1u);
  r = run_with(base + "/twice", {}, {"--device", "0,0"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("listed twice"), std::string::npos) << r.out;
}

// Two devices of unequal speed: device 0 whole (every compute unit) beside device 1 cut down
// to one (--device 0,1:1, a sub-device): placement by readiness gives the faster more pairs,
// and the matrices are the one-device run's within 1e-5 relative.
TEST(Ensemble, TheFasterDeviceTakesMorePairs) {
  const std::string base = test::scratch_dir("ensemble_unequal_devices");
  auto run_with = [&](const std::string& dir, const std::string& device) {
    std::vector<std::string> argv = {"env", "POCL_DEVICES=pthread pthread"};
    const auto e = ensemble(dir, {test::data("zinc_fingers")}, {"--quiet", "--threads", "2", "--device", device});
    argv.insert(argv.end(), e.begin(), e.end());
    return test::run(argv);
  };
  auto r = run_with(base + "/unequal", "0,1:1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json s = summary(base + "/unequal");
  ASSERT_EQ(s["devices"].size(), 2u);
  EXPECT_NE(s["devices"][1]["name"].get<std::string>().find("(1 compute units)"), std::string::npos) << s.dump();
  const auto whole = s["devices"][0]["pairs"].get<std::size_t>(), cut = s["devices"][1]["pairs"].get<std::size_t>();
  EXPECT_GT(cut, 0u) << "the slower device computes pairs too";
  EXPECT_GT(whole, cut) << s["devices"].dump();
  r = run_with(base + "/one", "0");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* m : {"G.csv", "RMSD.csv", "unmapped_fraction.csv"}) {
    const Matrix a = read(base + "/one/" + m), b = read(base + "/unequal/" + m);
    ASSERT_EQ(a.m.size(), b.m.size()) << m;
    for (std::size_t i = 0; i < a.m.size(); ++i)
      for (std::size_t j = 0; j < a.m[i].size(); ++j) {
        EXPECT_NEAR(a.m[i][j], b.m[i][j], 1e-5 * std::max(1.0, std::fabs(a.m[i][j]))) << m << " " << i << "," << j;
      }
  }
}

// On several devices the progress lines say how many pairs each device computed so far.
TEST(Ensemble, ProgressGivesThePairsPerDevice) {
  const std::string dir = test::scratch_dir("ensemble_progress_devices");
  std::vector<std::string> argv = {"env", "POCL_DEVICES=pthread pthread"};
  const auto e = ensemble(dir, {test::data("zinc_fingers/1ard.pdb"), test::data("zinc_fingers/1znf.pdb"),
                                test::data("zinc_fingers/5znf.pdb")},
                          {"--spacing", "1.5", "--device", "all"});
  argv.insert(argv.end(), e.begin(), e.end());
  const auto r = test::run(argv);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::string last;
  for (const std::string& line : test::lines_of(r.out))
    if (line.rfind("progress: ", 0) == 0) last = line;
  ASSERT_FALSE(last.empty()) << r.out;
  const std::size_t at = last.find("devices ");
  ASSERT_NE(at, std::string::npos) << last;
  int a = -1, b = -1;
  ASSERT_EQ(std::sscanf(last.c_str() + at, "devices %d+%d", &a, &b), 2) << last;
  EXPECT_EQ(a + b, 6) << last << " (the 6 off-diagonal pairs)";
}

// A device whose kernels fail (SURFDIFF_FAIL_DEVICE=1, one of two): its pairs move to the other
// device, each moved pair's journal record names the failure, the device is retired after two
// failures in a row, and the matrices are the one-device run's. With no device left to move to,
// the pairs are recorded failed with the device's error, and the run still completes.
TEST(Ensemble, ADeviceWhoseKernelsFailHasItsPairsMovedAndTheRunCompletes) {
  const std::string base = test::scratch_dir("ensemble_failing_device");
  const std::vector<std::string> members = {test::data("zinc_fingers/1ard.pdb"), test::data("zinc_fingers/1znf.pdb"),
                                            test::data("zinc_fingers/2drp1.pdb"), test::data("zinc_fingers/5znf.pdb")};
  auto run_with = [&](const std::string& dir, const std::string& failing, const std::string& device) {
    std::vector<std::string> argv = {"env", "POCL_DEVICES=pthread pthread", "SURFDIFF_FAIL_DEVICE=" + failing};
    const auto e = ensemble(dir, members, {"--spacing", "1.5", "--quiet", "--threads", "2", "--device", device});
    argv.insert(argv.end(), e.begin(), e.end());
    return test::run(argv);
  };
  auto r = run_with(base + "/one", "", "0");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run_with(base + "/failing", "1", "all");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("retired"), std::string::npos) << r.out;
  const nlohmann::json s = summary(base + "/failing");
  EXPECT_EQ(s["pairs"]["failed"].get<int>(), 0) << s.dump();
  EXPECT_TRUE(s["pairs"]["complete"].get<bool>());
  ASSERT_EQ(s["devices"].size(), 2u);
  EXPECT_FALSE(s["devices"][0]["retired"].get<bool>());
  EXPECT_TRUE(s["devices"][1]["retired"].get<bool>());
  EXPECT_EQ(s["devices"][1]["failed_pairs"].get<int>(), 2);
  EXPECT_EQ(s["devices"][1]["pairs"].get<int>(), 0);
  EXPECT_NE(s["devices"][1]["last_error"].get<std::string>().find("SURFDIFF_FAIL_DEVICE"), std::string::npos);
  std::size_t moved = 0;
  for (const std::string& line : test::lines_of(test::read_file(base + "/failing/journal.jsonl"))) {
    const auto j = nlohmann::json::parse(line);
    if (!j.contains("source") || j["source"] == j["target"]) continue;
    EXPECT_TRUE(j["ok"].get<bool>()) << line;
    EXPECT_EQ(j["device"].get<int>(), 0) << line;
    if (j.contains("device_errors")) {
      ++moved;
      EXPECT_NE(j["device_errors"].get<std::string>().find("device 1"), std::string::npos) << line;
    }
  }
  EXPECT_EQ(moved, 2u);
  for (const auto& f : fs::directory_iterator(base + "/one"))
    if (f.path().extension() == ".csv") {
      EXPECT_EQ(test::read_file(f.path().string()), test::read_file(base + "/failing/" + f.path().filename().string()))
          << f.path().filename();
    }

  // Only the failing device: every computed pair fails with its error; the run completes.
  r = run_with(base + "/alone", "1", "1");
  const nlohmann::json a = summary(base + "/alone");
  EXPECT_EQ(a["pairs"]["failed"].get<int>(), 16) << a.dump();
  EXPECT_TRUE(a["pairs"]["complete"].get<bool>());
  for (const auto& f : a["failures"]) {
    EXPECT_NE(f["error"].get<std::string>().find("SURFDIFF_FAIL_DEVICE"), std::string::npos) << f.dump();
  }
  const std::string journal = test::read_file(base + "/alone/journal.jsonl");
  EXPECT_NE(journal.find("SURFDIFF_FAIL_DEVICE"), std::string::npos);
}

// --trace: valid Chrome trace-event JSON with a span of every pair stage for every pair, on
// host worker tracks and a device-queue track, and each device's busy fraction in summary.json.
TEST(Ensemble, TraceHasASpanForEveryStageOfEveryPair) {
  const std::string dir = test::scratch_dir("ensemble_trace");
  const auto r = test::run(ensemble(dir, {test::data("zinc_fingers/1ard.pdb"), test::data("zinc_fingers/1znf.pdb"),
                                          test::data("zinc_fingers/5znf.pdb")},
                                    {"--spacing", "1.5", "--quiet", "--trace", dir + "/trace.json"}));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("trace written to " + dir + "/trace.json"), std::string::npos) << r.out;
  const nlohmann::json t = nlohmann::json::parse(test::read_file(dir + "/trace.json"));
  std::map<std::string, std::set<std::string>> stages_of_pair;  // "s_t" -> stages
  std::map<std::string, std::set<std::string>> member_stages;  // "member 0" -> stages
  std::set<int> device_tracks;
  for (const auto& e : t.at("traceEvents")) {
    if (e.at("ph") != "X") continue;
    EXPECT_GE(e.at("dur").get<double>(), 0.0);
    const std::string pair = e.at("args").at("pair"), name = e.at("name");
    if (e.at("pid") == 2) device_tracks.insert(e.at("tid").get<int>());
    if (name.rfind("member_", 0) == 0) member_stages[pair.substr(0, pair.find(' ', 7))].insert(name);
    else stages_of_pair[pair.substr(0, pair.find(' '))].insert(name);
    if (name == "align") {
      EXPECT_NE(pair.find(" -> "), std::string::npos) << "the members' labels: " << pair;
    }
  }
  ASSERT_EQ(member_stages.size(), 3u);
  for (const auto& [member, stages] : member_stages)
    for (const char* s : {"member_input", "member_density", "member_surface", "member_regularise", "member_finish"})
      EXPECT_TRUE(stages.count(s)) << member << " " << s;
  ASSERT_EQ(stages_of_pair.size(), 6u) << "the 6 off-diagonal pairs (a member against itself runs no stage)";
  for (const auto& [pair, stages] : stages_of_pair)
    for (const char* s : {"align", "lattice", "gvf", "map", "refine", "measure"}) EXPECT_TRUE(stages.count(s)) << pair << " " << s;
  EXPECT_EQ(device_tracks, (std::set<int>{0}));
  const double busy = summary(dir)["devices"][0]["busy_fraction"].get<double>();
  EXPECT_GT(busy, 0.0);
  EXPECT_LE(busy, 1.0);
}

