// Bad input and faults (docs/robustness.md): the rows no other test covers, and the fuzz regressions.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iterator>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "graph/journal.hpp"
#include "graph/output_lock.hpp"
#include "nodes/dcd.hpp"
#include "nodes/error.hpp"
#include "nodes/opendx.hpp"
#include "nodes/structure.hpp"
#include "nodes/trajectory.hpp"
#include "nodes/xtc.hpp"
#include "robustness_support.hpp"
#include "test_support.hpp"

using namespace surfdiff;
using test::expect_input_error;
using test::is_atom_line;
using test::join_lines;
using test::lines_of;
namespace fs = std::filesystem;
using test::cli;
using test::expect_clean_failure;
using test::files_in;

namespace {

const std::vector<std::string> kFast = {"--spacing", "1.5"};

}  // namespace


// Root reads files whatever their mode, so "unreadable" is shown with a file whose read()
// fails (/proc/self/mem at offset 0 gives EIO) and, for other users, with mode 000.
TEST(Robustness, UnreadableInputPaths) {
  const std::string dir = test::scratch_dir("rob_unreadable");
  const std::string out = dir + "/out.ply";
  expect_clean_failure(cli({"surface", "/proc/self/mem", "-o", out}), "/proc/self/mem", "cannot be read", "proc mem");
  // A path through a regular file.
  const std::string through = test::data("zinc_fingers/1znf.pdb") + "/x.pdb";
  expect_clean_failure(cli({"surface", through, "-o", out}), through, "no such file", "through a file");
  if (geteuid() != 0) {
    test::write_file(dir + "/locked.pdb", test::read_file(test::data("zinc_fingers/1znf.pdb")));
    chmod((dir + "/locked.pdb").c_str(), 0);
    expect_clean_failure(cli({"surface", dir + "/locked.pdb", "-o", out}), "locked.pdb", "cannot be read", "mode 000");
  }
  EXPECT_TRUE(files_in(dir).empty() || geteuid() != 0);
}

// A download cut short: the last record is incomplete. What is there must not be read as if
// it were whole, and the message says where the file ends.
TEST(Robustness, TruncatedStructureFiles) {
  const std::string dir = test::scratch_dir("rob_truncated");
  // PDB: cut inside the coordinates of an ATOM record, in the middle of the file.
  const std::string pdb = test::read_file(test::data("zinc_fingers/1znf.pdb"));
  const std::size_t atom = pdb.find("\nATOM", pdb.size() / 2);
  ASSERT_NE(atom, std::string::npos);
  test::write_file(dir + "/cut.pdb", pdb.substr(0, atom + 1 + 40));
  expect_input_error([&] { read_structures(dir + "/cut.pdb"); }, dir + "/cut.pdb", "truncated");

  // mmCIF (written by python gemmi from the same PDB): cut in the middle of an _atom_site row.
  const std::string cif = dir + "/whole.cif";
  ASSERT_EQ(test::run({test::python3(), std::string(SURFDIFF_SOURCE_DIR) + "/tests/reference/write_mmcif.py",
                       test::data("zinc_fingers/1znf.pdb"), cif})
                .exit_code,
            0);
  // python gemmi writes the _atom_site loop last, its rows without group_PDB: cut halfway
  // through the rows, 30 characters into a row, so that the loop's value count breaks.
  const std::string text = test::read_file(cif);
  const std::size_t header = text.rfind("\n_atom_site.");
  ASSERT_NE(header, std::string::npos);
  const std::size_t rows = text.find('\n', header + 1) + 1;
  const std::size_t row = text.find('\n', rows + (text.size() - rows) / 2);
  ASSERT_NE(row, std::string::npos);
  ASSERT_GT(text.find('\n', row + 1), row + 1 + 30) << "rows shorter than the cut";
  test::write_file(dir + "/cut.cif", text.substr(0, row + 1 + 30));
  expect_input_error([&] { read_structures(dir + "/cut.cif"); }, dir + "/cut.cif", "Wrong number of values in the loop");

  // PQR: the last line loses its charge and radius.
  const std::string pqr = test::read_file(test::data("pqr_electrostatics/2LZT-ASH66.pqr"));
  const std::size_t line = pqr.find("\nATOM", pqr.size() / 2);
  test::write_file(dir + "/cut.pqr", pqr.substr(0, line + 1 + 50));
  expect_input_error([&] { read_structures(dir + "/cut.pqr"); }, dir + "/cut.pqr", "fields");

  // The same through the command line: one line, nothing written.
  const std::string out = dir + "/out.ply";
  const std::map<std::string, std::string> problem = {
      {"cut.pdb", "truncated ATOM record"}, {"cut.cif", "Wrong number of values"}, {"cut.pqr", "fields"}};
  for (const auto& [name, what] : problem)
    expect_clean_failure(cli({"surface", dir + "/" + name, "-o", out}), dir + "/" + name, what, name);
  EXPECT_FALSE(test::file_exists(out));
}

// A numeric atom field that is not a number (issue 21): two lines spliced into one (a cut download
// appended to another file), a letter, a second minus sign. gemmi and strtod would read the number
// the first characters make and go on; every reader refuses the field by line, name and text.
TEST(Robustness, AtomFieldsThatAreNotNumbersAreRefusedInEveryReader) {
  const std::string dir = test::scratch_dir("rob_not_a_number");
  // PDB: the 1znf record in the middle of the file, changed three ways.
  const std::vector<std::string> pdb = lines_of(test::read_file(test::data("zinc_fingers/1znf.pdb")));
  std::size_t at = pdb.size() / 2;
  while (!is_atom_line(pdb[at]) || !is_atom_line(pdb[at + 1])) ++at;
  const std::string n = std::to_string(at + 1);
  const auto pdb_case = [&](const std::string& name, const std::string& line, const std::string& problem) {
    std::vector<std::string> l = pdb;
    l[at] = line;
    if (name == "spliced") l.erase(l.begin() + std::ptrdiff_t(at) + 1);
    test::write_file(dir + "/" + name + ".pdb", join_lines(l));
    expect_input_error([&] { read_structures(dir + "/" + name + ".pdb"); }, dir + "/" + name + ".pdb", problem);
  };
  // Cut inside y (column 41), the next record appended: y holds the start of "ATOM".
  const std::string spliced = pdb[at].substr(0, 40) + pdb[at + 1];
  std::string y = spliced.substr(38, 8);
  y.erase(0, y.find_first_not_of(' '));
  y.erase(y.find_last_not_of(' ') + 1);
  ASSERT_NE(y.find("AT"), std::string::npos) << y;
  pdb_case("spliced", spliced, "line " + n + ": y '" + y + "' is not a number");
  pdb_case("lettered", pdb[at].substr(0, 60) + "  1O.0" + pdb[at].substr(66), "line " + n + ": B-factor '1O.0' is not a number");
  pdb_case("doubled", pdb[at].substr(0, 30) + " --1.234" + pdb[at].substr(38), "line " + n + ": x '--1.234' is not a number");
  pdb_case("occupancy", pdb[at].substr(0, 54) + "1.00-5" + pdb[at].substr(60), "line " + n + ": occupancy '1.00-5' is not a number");
  // Blank occupancy and B factor (files written without them) are still read.
  std::vector<std::string> blank = pdb;
  blank[at] = pdb[at].substr(0, 54) + std::string(12, ' ') + pdb[at].substr(66);
  test::write_file(dir + "/blank.pdb", join_lines(blank));
  EXPECT_EQ(read_structures(dir + "/blank.pdb")[0].atoms.size(), read_structures(test::data("zinc_fingers/1znf.pdb"))[0].atoms.size());

  // mmCIF written by python gemmi: one value of the middle _atom_site row changed.
  const std::string cif = dir + "/whole.cif";
  ASSERT_EQ(test::run({test::python3(), std::string(SURFDIFF_SOURCE_DIR) + "/tests/reference/write_mmcif.py",
                       test::data("zinc_fingers/1znf.pdb"), cif})
                .exit_code,
            0);
  const std::vector<std::string> rows = lines_of(test::read_file(cif));
  std::vector<std::string> tags;
  std::size_t first_row = 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].rfind("_atom_site.", 0) == 0) {
      tags.push_back(rows[i]);
      first_row = i + 1;
    }
  ASSERT_GT(tags.size(), 10u);
  const std::size_t row = (first_row + rows.size()) / 2;
  const auto cif_case = [&](const std::string& name, const std::string& tag, const std::string& value,
                            bool refused) {
    std::istringstream in(rows[row]);
    std::vector<std::string> values{std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
    ASSERT_EQ(values.size(), tags.size());
    values[std::size_t(std::find(tags.begin(), tags.end(), tag) - tags.begin())] = value;
    std::vector<std::string> l = rows;
    l[row].clear();
    for (const std::string& v : values) l[row] += v + " ";
    test::write_file(dir + "/" + name + ".cif", join_lines(l));
    if (!refused)
      EXPECT_NO_THROW(read_structures(dir + "/" + name + ".cif")) << name;
    else
      expect_input_error([&] { read_structures(dir + "/" + name + ".cif"); }, dir + "/" + name + ".cif",
                         "line " + std::to_string(row + 1) + ": " + tag + " '" + value + "' is not a number");
  };
  cif_case("spliced", "_atom_site.Cartn_y", "12.345-6.789", true);
  cif_case("lettered", "_atom_site.occupancy", "1.O", true);
  cif_case("doubled", "_atom_site.Cartn_x", "--5.698", true);
  cif_case("b_doubled", "_atom_site.B_iso_or_equiv", "0--", true);
  cif_case("uncertainty", "_atom_site.Cartn_z", "0.464(3)", false);  // mmCIF's standard uncertainty
  cif_case("null_b", "_atom_site.B_iso_or_equiv", "?", false);       // gemmi's default, 50

  // PQR: whitespace-separated, so a spliced pair of numbers is one token.
  const std::vector<std::string> pqr = lines_of(test::read_file(test::data("pqr_electrostatics/2LZT-ASH66.pqr")));
  std::size_t p = pqr.size() / 2;
  while (!is_atom_line(pqr[p])) ++p;
  const auto pqr_case = [&](const std::string& name, std::size_t from_end, const std::string& value,
                            const std::string& field) {
    std::istringstream in(pqr[p]);
    std::vector<std::string> t{std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
    t[t.size() - from_end] = value;
    std::vector<std::string> l = pqr;
    l[p].clear();
    for (const std::string& v : t) l[p] += v + " ";
    test::write_file(dir + "/" + name + ".pqr", join_lines(l));
    expect_input_error([&] { read_structures(dir + "/" + name + ".pqr"); }, dir + "/" + name + ".pqr",
                       "line " + std::to_string(p + 1) + ": " + field + " '" + value + "' is not a number");
  };
  pqr_case("spliced", 5, "12.345-6.789", "x");
  pqr_case("lettered", 2, "0.4a", "charge");
  pqr_case("doubled", 1, "--1.5", "radius");
  pqr_case("hex", 3, "0x1p3", "z");  // strtod reads hexadecimal floats

  // Through the command line: one line, nothing written.
  const std::string out = dir + "/out.ply";
  for (const std::string name : {"spliced.pdb", "spliced.cif", "spliced.pqr"})
    expect_clean_failure(cli({"surface", dir + "/" + name, "-o", out}), dir + "/" + name, "is not a number", name);
  EXPECT_FALSE(test::file_exists(out));
}

// Coordinates far apart ask for a lattice beyond --max-voxels: refused before anything is
// allocated, with the estimate in MB and the flag that raises the budget. A coordinate beyond
// 1e5 Å (1e30 in a PQR) is refused by the reader itself.
TEST(Robustness, HugeCoordinatesAreRefusedBeforeAllocating) {
  const std::string dir = test::scratch_dir("rob_huge");
  std::vector<std::string> pdb = lines_of(test::read_file(test::data("zinc_fingers/1znf.pdb")));
  for (std::string& l : pdb)
    if (is_atom_line(l)) { l.replace(30, 24, "9999.9999999.9999999.999"); break; }
  test::write_file(dir + "/far.pdb", join_lines(pdb));
  test::write_file(dir + "/huge.pqr",
                   "ATOM      1  N   LYS     1       1e30   4.770  13.995 -0.3200 2.0000\n"
                   "ATOM      2  CA  LYS     1       2.967   4.770  13.995  0.1000 2.0000\n");
  struct Case {
    std::string name, where, problem;
  };
  for (const Case& c : {Case{"far.pdb", "--max-voxels", "MB"}, Case{"huge.pqr", dir + "/huge.pqr", "beyond 1e5 A"}}) {
    const std::string out = dir + "/" + c.name + ".ply";
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = cli({"surface", dir + "/" + c.name, "-o", out});
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    expect_clean_failure(r, c.where, c.problem, c.name);
    EXPECT_LT(seconds, 20.0) << c.name;  // refused up front, not after filling memory
    EXPECT_FALSE(test::file_exists(out));
  }
  // far.pdb's message: the count, the dimensions, the estimate and both ways out.
  const auto far = cli({"surface", dir + "/far.pdb", "-o", dir + "/far.ply", "--spacing", "1.0"});
  EXPECT_NE(far.out.find("the lattice would have "), std::string::npos) << far.out;
  EXPECT_NE(far.out.find("raise --max-voxels or use a coarser --spacing"), std::string::npos) << far.out;
}

// A pair whose members lie far apart (--no-align keeps them there). The pair lattice covers
// both: beyond --max-voxels it is refused before the pair's fields are allocated; within the
// budget the pair is computed and, as documented, nothing maps: 100 % unmapped, exit 0.
TEST(Robustness, PairFarApartIsRefusedOrEntirelyUnmapped) {
  const std::string dir = test::scratch_dir("rob_far_pair");
  const std::string target = test::data("zinc_fingers/1znf.pdb");
  auto moved_by = [&](double dx, const std::string& path) {
    std::vector<std::string> moved = lines_of(test::read_file(target));
    for (std::string& l : moved)
      if (is_atom_line(l) && l.size() >= 54) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "%8.3f", std::stod(l.substr(30, 8)) + dx);
        l.replace(30, 8, buf);
      }
    test::write_file(path, join_lines(moved));
  };
  // 5000 Å apart at 1 Å: about 9.8 M voxels, over a budget of 2 M.
  moved_by(5000.0, dir + "/far.pdb");
  auto r = cli({"pair", dir + "/far.pdb", target, "-o", dir + "/refused", "--no-align", "--spacing", "1.0",
                "--potential", "none", "--max-voxels", "2000000"});
  expect_clean_failure(r, "--max-voxels", "MB", "pair far apart");
  EXPECT_NE(r.out.find("the pair lattice of"), std::string::npos) << r.out;
  EXPECT_TRUE(files_in(dir + "/refused").empty());

  // 100 Å apart: within the budget; the GVF does not reach across the gap, no triangle maps.
  moved_by(100.0, dir + "/apart.pdb");
  r = cli({"pair", dir + "/apart.pdb", target, "-o", dir + "/apart", "--no-align", "--spacing", "1.0", "--potential",
           "none"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("(100.00 % of"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(test::read_file(dir + "/apart/result.json"));
  const auto& d = j["descriptors"];
  EXPECT_EQ(d["unmapped_fraction"].get<double>(), 1.0) << d.dump();
  EXPECT_EQ(d["mapped_area"].get<double>(), 0.0) << d.dump();
  EXPECT_GT(d["total_area"].get<double>(), 0.0) << d.dump();
}

// Degenerate structures: duplicated atom records, one atom, chains that do not align.
TEST(Robustness, DuplicateAtomsOneAtomAndChainsThatDoNotAlign) {
  const std::string dir = test::scratch_dir("rob_degenerate");
  // Every ATOM record twice (a file concatenated onto itself without MODEL records).
  std::vector<std::string> dup;
  for (const std::string& l : lines_of(test::read_file(test::data("zinc_fingers/1znf.pdb"))))
    if (is_atom_line(l)) dup.push_back(l), dup.push_back(l);
  test::write_file(dir + "/dup.pdb", join_lines(dup));
  expect_clean_failure(cli({"surface", dir + "/dup.pdb", "-o", dir + "/dup.ply"}), "dup.pdb", "appears twice", "dup");
  EXPECT_FALSE(test::file_exists(dir + "/dup.ply"));

  // One atom: its surface is a sphere; a pair of one-atom structures cannot be aligned.
  test::write_file(dir + "/one.pdb", "ATOM      1  CA  GLY A   1       1.000   2.000   3.000  1.00  0.00           C\nEND\n");
  auto r = cli({"surface", dir + "/one.pdb", "-o", dir + "/one.ply", "--spacing", "0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("genus 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("components 1"), std::string::npos) << r.out;
  r = cli({"pair", dir + "/one.pdb", dir + "/one.pdb", "-o", dir + "/one_pair", "--spacing", "0.5"});
  expect_clean_failure(r, "one.pdb", "matched", "one-atom pair");
  EXPECT_TRUE(files_in(dir + "/one_pair").empty());

  // Chains that do not align: the chain selected is in the source but not in the target.
  r = cli({"pair", test::data("calb/1tca.pdb"), test::data("calb/1tca_md_frame2050.pdb"), "-o", dir + "/chains",
           "--chains", "A", "--spacing", "2.0"});
  expect_clean_failure(r, "1tca_md_frame2050.pdb", "chain 'A' is not in the file", "chains");
  EXPECT_TRUE(files_in(dir + "/chains").empty());
}

// Out-of-range and malformed options: refused before any input is read, naming the option.
TEST(Robustness, ParametersOutOfRangeNameTheOption) {
  const std::string dir = test::scratch_dir("rob_params");
  const std::string s = test::data("zinc_fingers/1znf.pdb"), t = test::data("zinc_fingers/1zaa1.pdb");
  struct Case {
    std::vector<std::string> args;
    std::string option;
  };
  const std::vector<Case> pair_cases = {
      {{"--gvf-dt", "0.5"}, "--gvf-dt"},          {{"--gvf-iterations", "-1"}, "--gvf-iterations"},
      {{"--map-step", "0"}, "--map-step"},        {{"--map-iterations", "-1"}, "--map-iterations"},
      {{"--refine-levels", "-1"}, "--refine-levels"}, {{"--refine-edge", "0"}, "--refine-edge"},
      {{"--cutoff", "0"}, "--cutoff"},            {{"--radius-scale", "-1"}, "--radius-scale"},
      {{"--align-atoms", "sidechains"}, "--align-atoms"}, {{"--spacing", "nan"}, "--spacing"},
      {{"--iso", "1e400"}, "--iso"},              {{"--spacing", "abc"}, "--spacing"},  // CLI11's own parse error
      // A flag's value beyond 64 bits: CLI11's stoll throws std::out_of_range out of parse
      // (fuzz_cli, regression cli/flag-value-beyond-64-bits-cli11-stoll).
      {{"--no-align=58888888888888888888888888"}, "--no-align"},
  };
  for (const Case& c : pair_cases) {
    std::vector<std::string> argv = {"pair", s, t, "-o", dir + "/out"};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    expect_clean_failure(cli(argv), c.option, "", c.option);
  }
  const std::vector<Case> ensemble_cases = {
      {{"--threads", "-1"}, "--threads"},
      {{"--memory-budget", "0"}, "--memory-budget"},
      {{"--frames", "5:2", "--topology", test::data("adk/adk_closed.pdb")}, "--frames"},
      {{"--frames", "a:b", "--topology", test::data("adk/adk_closed.pdb")}, "--frames"},
      {{"--pairs", "some"}, "--pairs"},
  };
  for (const Case& c : ensemble_cases) {
    std::vector<std::string> argv = {"ensemble", test::data("adk/adk_dims.dcd"), "-o", dir + "/ens", "--quiet"};
    if (c.option != "--frames") argv = {"ensemble", s, t, "-o", dir + "/ens", "--quiet"};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    expect_clean_failure(cli(argv), c.option, "", c.option);
  }
  EXPECT_TRUE(files_in(dir).empty());
}

// An error that names an option names one the user can give (issue 21: --gvf-check-every,
// --map-check-every and --unmapped-tolerance were named and did not exist). Every
// InputError("--option", ...) in the sources is checked against the options the subcommands'
// --help lists (surfdiff-mpi's too, where it is built).
TEST(Robustness, ErrorMessagesNameOnlyOptionsThatExist) {
  std::string help;
  for (const char* command : {"devices", "surface", "pair", "render", "plot", "view", "ensemble", "merge"})
    help += cli({command, "--help"}).out;
  const std::string mpi = (fs::path(test::surfdiff_binary()).parent_path() / "surfdiff-mpi").string();
  // Without leak detection: in the sanitized build Open MPI's exit-time leaks (which the MPI tests
  // suppress with their own preload) would end the help run before it prints.
  if (test::file_exists(mpi)) help += test::run({"/usr/bin/env", "ASAN_OPTIONS=detect_leaks=0:detect_odr_violation=0", mpi, "--help"}).out;
  const std::regex option(R"(--[a-z0-9][a-z0-9-]*)");
  std::set<std::string> offered;
  for (auto it = std::sregex_iterator(help.begin(), help.end(), option); it != std::sregex_iterator(); ++it)
    offered.insert(it->str());
  ASSERT_GT(offered.size(), 40u) << help;

  const std::regex named(R"re(InputError\(\s*"(--[a-z0-9][a-z0-9-]*)")re");
  std::size_t checked = 0;
  for (const char* dir : {"apps", "graph", "nodes", "render", "opencl"})
    for (const auto& e : fs::recursive_directory_iterator(std::string(SURFDIFF_SOURCE_DIR) + "/" + dir)) {
      if (e.path().extension() != ".cpp" && e.path().extension() != ".hpp") continue;
      const std::string text = test::read_file(e.path().string());
      for (auto it = std::sregex_iterator(text.begin(), text.end(), named); it != std::sregex_iterator(); ++it, ++checked)
        EXPECT_TRUE(offered.count((*it)[1].str())) << e.path().string() << " names " << (*it)[1].str()
                                                     << ", which no command offers";
    }
  EXPECT_GT(checked, 30u);
}

// Every input the fuzzers found a crash with (tests/regressions/<target>/) is read again the
// way its fuzz target reads it: it must give an InputError or a valid result, never a crash.
TEST(Robustness, FuzzRegressionsStayFixed) {
  const fs::path root = fs::path(SURFDIFF_SOURCE_DIR) / "tests" / "regressions";
  ASSERT_TRUE(fs::is_directory(root)) << root;
  const std::string dir = test::scratch_dir("rob_regressions");
  std::size_t replayed = 0;
  for (const auto& target : fs::directory_iterator(root)) {
    if (!target.is_directory()) continue;
    const std::string name = target.path().filename().string();
    for (const auto& input : fs::directory_iterator(target.path())) {
      const std::string bytes = test::read_file(input.path().string());
      SCOPED_TRACE(input.path().string());
      ++replayed;
      const auto clean = [&](const std::function<void()>& f) {
        try {
          f();
        } catch (const InputError& e) {
          EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
        } catch (const std::exception& e) {
          ADD_FAILURE() << "not an InputError: " << e.what();
        }
      };
      if (name == "dx") {
        clean([&] { parse_opendx(bytes, input.path().string()); });
        continue;
      }
      if (name == "cli") {
        // fuzz_cli's input is an argument vector, one argument a line; here it is given to the
        // real binary (run in a scratch folder, under a time limit), which must end with its
        // result or with "surfdiff: error: ..." and exit 1 or CLI11's code (100-127), never a
        // signal, a timeout or a sanitizer's exit status.
        std::vector<std::string> argv = {"timeout", "300", "env", "-C", dir, test::surfdiff_binary()};
        std::string arg;
        for (const char c : bytes) {
          if (c == '\n') argv.push_back(arg), arg.clear();
          else if (c != '\0') arg.push_back(c);  // argv cannot hold a NUL; fuzz_cli keeps it
        }
        if (!arg.empty()) argv.push_back(arg);
        const test::CommandResult r = test::run(argv);
        const bool refused = r.exit_code == 1 || (r.exit_code >= 100 && r.exit_code < 124);
        EXPECT_TRUE(r.exit_code == 0 || refused) << "exit " << r.exit_code << ":\n" << r.out;
        if (refused) {
          const std::vector<std::string> lines = lines_of(r.out);
          EXPECT_TRUE(std::any_of(lines.begin(), lines.end(),
                                  [](const std::string& l) { return l.rfind("surfdiff: error: ", 0) == 0; }))
              << r.out;
        }
        continue;
      }
      const std::map<std::string, std::string> ext = {{"pdb", ".pdb"}, {"mmcif", ".cif"}, {"pqr", ".pqr"},
                                                      {"dcd", ".dcd"}, {"xtc", ".xtc"}};
      ASSERT_TRUE(ext.count(name)) << "unknown regression folder " << name;
      const std::string path = dir + "/input" + ext.at(name);
      test::write_file(path, bytes);
      if (name == "dcd" || name == "xtc") {
        clean([&] {
          std::unique_ptr<DcdFile> d;
          std::unique_ptr<XtcFile> x;
          std::size_t frames = 0;
          if (name == "dcd") d = std::make_unique<DcdFile>(path), frames = d->frames();
          else x = std::make_unique<XtcFile>(path), frames = x->frames();
          for (std::size_t f = 0; f <= std::min<std::size_t>(frames, 64); ++f)
            clean([&] { d ? (void)d->read_frame(f) : (void)x->read_frame(f); });
        });
        clean([&] { read_trajectory(path, FrameSelection{0, -1, 3}); });
      } else {
        clean([&] { read_structures(path); });
      }
    }
  }
  std::printf("replayed %zu fuzz regression inputs\n", replayed);
  EXPECT_GT(replayed, 0u);
}
