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
#include "test_support.hpp"

using namespace surfdiff;
using test::expect_input_error;
using test::is_atom_line;
using test::join_lines;
using test::lines_of;
namespace fs = std::filesystem;

namespace {

test::CommandResult cli(std::vector<std::string> args) {
  args.insert(args.begin(), test::surfdiff_binary());
  return test::run(args);
}

// The contract for bad input on the command line: exit status ≠ 0, not a signal, one line
// "surfdiff: error: <where>: <problem>" that names `where` and contains `problem`.
void expect_clean_failure(const test::CommandResult& r, const std::string& where, const std::string& problem,
                          const std::string& what) {
  EXPECT_NE(r.exit_code, 0) << what << ": " << r.out;
  EXPECT_LT(r.exit_code, 128) << what << " died of a signal: " << r.out;
  EXPECT_EQ(r.out.rfind("surfdiff: error: ", 0), 0u) << what << ": " << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << what << ": " << r.out;
  EXPECT_NE(r.out.find(where), std::string::npos) << what << ": " << r.out;
  EXPECT_NE(r.out.find(problem), std::string::npos) << what << ": " << r.out;
}

// Files in dir (recursively), temporaries included: what a failed run left behind.
std::vector<std::string> files_in(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file()) out.push_back(e.path().string());
  return out;
}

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

// A full and a read-only output file system (tmpfs mounts; needs root, as CI runs).
TEST(Robustness, FullOrReadOnlyOutputDirectoryLeavesNothing) {
  const std::string base = test::scratch_dir("rob_full");
  const std::string full = base + "/full", ro = base + "/ro";
  fs::create_directories(full);
  fs::create_directories(ro);
  if (mount("tmpfs", full.c_str(), "tmpfs", 0, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root): " << std::strerror(errno);
  ASSERT_EQ(mount("tmpfs", ro.c_str(), "tmpfs", MS_RDONLY, "size=64k"), 0) << std::strerror(errno);
  struct Unmount {
    std::string a, b;
    ~Unmount() { umount(a.c_str()), umount(b.c_str()); }
  } unmount{full, ro};

  const std::string protein = test::data("calb/1tca.pdb");
  // surface: the PLY (≈ 1 MB at 1 Å) does not fit in 64 KiB.
  auto r = cli({"surface", protein, "-o", full + "/s.ply", "--spacing", "1.0"});
  expect_clean_failure(r, full + "/s.ply", "writing failed", "surface full");
  r = cli({"surface", protein, "-o", ro + "/s.ply", "--spacing", "2.0"});
  expect_clean_failure(r, ro + "/s.ply", "Read-only file system", "surface read-only");
  // pair: mapped.ply fails; result.json must not appear without it.
  const std::string s = test::data("zinc_fingers/1znf.pdb"), t = test::data("zinc_fingers/1zaa1.pdb");
  r = cli({"pair", s, t, "-o", full + "/pair", "--spacing", "1.0", "--potential", "none"});
  expect_clean_failure(r, "mapped.ply", "writing failed", "pair full");
  r = cli({"pair", s, t, "-o", ro + "/pair", "--spacing", "1.5", "--potential", "none"});
  expect_clean_failure(r, ro + "/pair", "Read-only file system", "pair read-only");
  // ensemble into a read-only directory: refused before any pair is computed.
  r = cli({"ensemble", s, t, "-o", ro + "/ens", "--spacing", "1.5", "--quiet"});
  expect_clean_failure(r, ro + "/ens", "Read-only file system", "ensemble read-only");
  for (const std::string& f : files_in(full)) ADD_FAILURE() << "left behind: " << f;
  for (const std::string& f : files_in(ro)) ADD_FAILURE() << "left behind: " << f;
}

// SIGTERM in the middle of an ensemble: the pairs in flight finish, the journal is written,
// the exit status is 128 + SIGTERM; --resume then finishes with the matrices of a run that was
// never interrupted. (SIGKILL + --resume: test_ensemble.)
// A disk with room for mapped.ply but not for mapped.vtp (about twice its size): the pair fails
// naming mapped.vtp and leaves neither file (nor result.json) behind.
TEST(Robustness, PairWhoseVtpDoesNotFitLeavesNoPly) {
  const std::string base = test::scratch_dir("rob_vtp_full");
  const std::string s = test::data("zinc_fingers/1znf.pdb"), t = test::data("zinc_fingers/1zaa1.pdb");
  const std::vector<std::string> pair = {"pair", s, t, "--spacing", "1.5", "--potential", "none", "-o"};
  auto args = pair;
  args.push_back(base + "/sizes");
  ASSERT_EQ(cli(args).exit_code, 0);
  const auto ply = fs::file_size(base + "/sizes/mapped.ply"), vtp = fs::file_size(base + "/sizes/mapped.vtp");
  ASSERT_GT(vtp, ply + 64 * 1024);
  const std::string full = base + "/full";
  fs::create_directories(full);
  const std::string size = "size=" + std::to_string((ply + 64 * 1024) / 1024) + "k";
  if (mount("tmpfs", full.c_str(), "tmpfs", 0, size.c_str()) != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root): " << std::strerror(errno);
  struct Unmount {
    std::string a;
    ~Unmount() { umount(a.c_str()); }
  } unmount{full};
  args = pair;
  args.push_back(full + "/pair");
  expect_clean_failure(cli(args), "mapped.vtp", "writing failed", "vtp full");
  for (const std::string& f : files_in(full)) ADD_FAILURE() << "left behind: " << f;
}

namespace {

// A command running in the background, its output (stdout and stderr) on a pipe.
struct Background {
  pid_t pid = -1;
  int out = -1;
};
Background start(std::vector<std::string> argv) {
  int pipefd[2];
  if (pipe(pipefd) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    dup2(pipefd[1], 1), dup2(pipefd[1], 2);
    close(pipefd[0]), close(pipefd[1]);
    execv(args[0], args.data());
    _exit(127);
  }
  close(pipefd[1]);
  return {pid, pipefd[0]};
}

}  // namespace

// Also with two devices (POCL_DEVICES="pthread pthread", --device all): the interrupted run and
// its resume give the one-device matrices.
TEST(Robustness, SigtermDuringEnsembleThenResumeIsIdentical) {
  const std::string base = test::scratch_dir("rob_sigterm");
  const std::vector<std::string> names = {"1ard", "1bboN", "1paa", "1sp1", "1sp2", "1znf", "3znf", "5znf"};
  std::string list;
  for (const std::string& n : names) list += test::data("zinc_fingers/" + n + ".pdb") + "\n";
  test::write_file(base + "/members.txt", list);
  const std::size_t pairs = names.size() * names.size();
  const std::vector<std::string> common = {"--spacing", "1.5", "--quiet", "--threads", "2"};
  auto ensemble = [&](const std::string& out, bool resume, bool two_devices) {
    std::vector<std::string> argv = {test::surfdiff_binary(), "ensemble", base + "/members.txt", "-o", out};
    argv.insert(argv.end(), common.begin(), common.end());
    if (resume) argv.push_back("--resume");
    if (two_devices) {
      argv.insert(argv.begin(), {"/usr/bin/env", "POCL_DEVICES=pthread pthread"});
      argv.insert(argv.end(), {"--device", "all"});
    }
    return argv;
  };
  const std::string whole = base + "/whole";
  ASSERT_EQ(test::run(ensemble(whole, false, false)).exit_code, 0);
  for (const bool two_devices : {false, true}) {
    SCOPED_TRACE(two_devices ? "two devices" : "one device");
    const std::string cut = base + (two_devices ? "/cut_two_devices" : "/cut");

    const Background run = start(ensemble(cut, false, two_devices));
    ASSERT_GT(run.pid, 0);
    const pid_t pid = run.pid;
    std::size_t lines = 0;
    for (int wait = 0; wait < 12000 && lines < 1 + pairs / 3; ++wait) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      const std::string j = test::read_file(cut + "/journal.jsonl");
      lines = std::size_t(std::count(j.begin(), j.end(), '\n'));
    }
    ASSERT_GT(lines, 1u) << "no pair finished in time";
    kill(pid, SIGTERM);
    std::string out;
    char buf[4096];
    for (ssize_t n; (n = read(run.out, buf, sizeof buf)) > 0;) out.append(buf, std::size_t(n));
    close(run.out);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping cleanly: " << out;
    EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM) << out;
    EXPECT_NE(out.find("interrupted by signal 15"), std::string::npos) << out;
    EXPECT_NE(out.find("--resume"), std::string::npos) << out;

    // The journal is whole: a header, then one complete JSON record a line, no pair twice.
    const std::string journal = test::read_file(cut + "/journal.jsonl");
    ASSERT_FALSE(journal.empty());
    EXPECT_EQ(journal.back(), '\n');
    std::vector<std::string> records = lines_of(journal);
    ASSERT_GE(records.size(), lines);
    const std::size_t done = records.size() - 1;
    EXPECT_LT(done, pairs);
    std::set<std::pair<int, int>> seen;
    for (std::size_t i = 1; i < records.size(); ++i) {
      const auto j = nlohmann::json::parse(records[i]);  // throws (fails the test) on a torn line
      EXPECT_TRUE(seen.insert({j["source"].get<int>(), j["target"].get<int>()}).second) << records[i];
    }
    const auto interrupted = nlohmann::json::parse(test::read_file(cut + "/summary.json"));
    EXPECT_TRUE(interrupted["interrupted"].get<bool>());

    const auto r = test::run(ensemble(cut, true, two_devices));
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const auto s = nlohmann::json::parse(test::read_file(cut + "/summary.json"));
    EXPECT_EQ(s["pairs"]["resumed"].get<std::size_t>(), done);
    EXPECT_EQ(s["pairs"]["computed"].get<std::size_t>(), pairs - done);
    for (const char* name : {"G.csv", "G_all.csv", "RMSD.csv", "unmapped_fraction.csv", "G_sym.csv"})
      EXPECT_EQ(test::read_file(whole + "/" + name), test::read_file(cut + "/" + name)) << name;
    if (two_devices) {
      EXPECT_EQ(s["devices"].size(), 2u) << s.dump();
    }
  }
}

namespace {

// Waits for it to end: its output and exit status (128 + N for signal N).
test::CommandResult finish(Background& b) {
  test::CommandResult r;
  char buf[4096];
  for (ssize_t n; (n = read(b.out, buf, sizeof buf)) > 0;) r.out.append(buf, std::size_t(n));
  close(b.out);
  int status = 0;
  waitpid(b.pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}
// Waits until the run holds the lock of `what` in dir (its pid written there): true, or false
// after 60 s.
bool wait_for_lock(const std::string& dir, const std::string& what, pid_t pid) {
  for (int i = 0; i < 12000; ++i) {
    if (test::file_exists(dir + "/.surfdiff-" + what + ".lock") &&
        test::read_file(dir + "/.surfdiff-" + what + ".lock").rfind(std::to_string(pid) + " ", 0) == 0)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}
std::string host() {
  char name[256] = {0};
  gethostname(name, sizeof name - 1);
  return name;
}

}  // namespace

// Two runs into one output directory (issue 21: both exited 0 and interleaved one journal). The
// first holds an advisory lock for its life; the second refuses at once, naming its pid and
// host, and writes nothing; a lock left by a killed run is taken over, saying so.
TEST(Robustness, OneWriterPerOutputDirectory) {
  const std::string base = test::scratch_dir("rob_lock"), out = base + "/out";
  const std::vector<std::string> members = {test::data("zinc_fingers/1znf.pdb"), test::data("zinc_fingers/1zaa1.pdb"),
                                            test::data("zinc_fingers/5znf.pdb")};
  const auto ensemble = [&](const std::string& dir, std::vector<std::string> extra) {
    std::vector<std::string> argv = {test::surfdiff_binary(), "ensemble"};
    argv.insert(argv.end(), members.begin(), members.end());
    argv.insert(argv.end(), {"-o", dir, "--spacing", "1.5", "--quiet", "--threads", "1"});
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  };
  // The first run is stopped (SIGSTOP) once it holds the lock, so the second surely meets it.
  Background first = start(ensemble(out, {}));
  ASSERT_TRUE(wait_for_lock(out, "journal.jsonl", first.pid));
  kill(first.pid, SIGSTOP);
  const std::string journal_before = test::read_file(out + "/journal.jsonl");
  const std::string who = "another surfdiff run (pid " + std::to_string(first.pid) + " on host " + host() + ")";
  const auto t0 = std::chrono::steady_clock::now();
  const test::CommandResult second = test::run(ensemble(out, {}));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  expect_clean_failure(second, out, who + " is writing journal.jsonl here", "second ensemble");
  EXPECT_EQ(test::read_file(out + "/journal.jsonl"), journal_before) << "the second run touched the journal";
  std::printf("the second run refused after %.2f s\n", seconds);
  kill(first.pid, SIGCONT);
  const test::CommandResult whole = finish(first);
  ASSERT_EQ(whole.exit_code, 0) << whole.out;
  const std::vector<std::string> lines = lines_of(test::read_file(out + "/journal.jsonl"));
  ASSERT_EQ(lines.size(), 1u + 9u);
  for (const std::string& l : lines) EXPECT_TRUE(nlohmann::json::accept(l)) << l;
  const std::string matrix = test::read_file(out + "/G.csv");

  // A run killed while it holds the lock: the next takes the lock over and says whose it was.
  Background killed = start(ensemble(base + "/killed", {}));
  ASSERT_TRUE(wait_for_lock(base + "/killed", "journal.jsonl", killed.pid));
  kill(killed.pid, SIGKILL);
  EXPECT_EQ(finish(killed).exit_code, 128 + SIGKILL);
  const test::CommandResult resumed = test::run(ensemble(base + "/killed", {"--resume"}));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("taking over the lock on journal.jsonl of pid " + std::to_string(killed.pid) + " on host " +
                             host() + ", which is no longer running"),
            std::string::npos)
      << resumed.out;
  EXPECT_EQ(test::read_file(base + "/killed/G.csv"), matrix);

  // merge: the matrices of a directory have one writer too (the lock held here, in the test).
  const test::CommandResult shard = test::run(ensemble(base + "/shards", {"--shard", "1/1"}));
  ASSERT_EQ(shard.exit_code, 0) << shard.out;
  {
    const OutputLock held(base + "/shards", "matrices");
    const test::CommandResult merge = cli({"merge", base + "/shards"});
    expect_clean_failure(merge, base + "/shards",
                         "another surfdiff run (pid " + std::to_string(getpid()) + " on host " + host() +
                             ") is writing matrices here",
                         "merge beside a writer");
    EXPECT_FALSE(test::file_exists(base + "/shards/G.csv"));
  }
  const test::CommandResult merge = cli({"merge", base + "/shards"});
  ASSERT_EQ(merge.exit_code, 0) << merge.out;
  EXPECT_EQ(test::read_file(base + "/shards/G.csv"), matrix);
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

// The output file system fills up in the middle of an ensemble (a tmpfs sized to hold about
// half the journal): one clear error naming the journal, the lines written stay valid, and once
// there is space again (the tmpfs remounted larger) --resume completes it with the matrices of a
// run that never failed.
TEST(Robustness, DiskFullMidEnsembleThenResumeIsIdentical) {
  const std::string base = test::scratch_dir("rob_disk_full"), full = base + "/full";
  fs::create_directories(full);
  if (mount("tmpfs", full.c_str(), "tmpfs", 0, "size=1m") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root): " << std::strerror(errno);
  struct Unmount {
    std::string dir;
    ~Unmount() { umount(dir.c_str()); }
  } unmount{full};
  std::vector<std::string> argv = {test::surfdiff_binary(), "ensemble"};
  for (const char* m : {"1ard", "1znf", "1zaa1", "3znf", "5znf"}) argv.push_back(test::data("zinc_fingers/") + m + ".pdb");
  argv.insert(argv.end(), {"--spacing", "1.5", "--quiet", "--threads", "2", "-o"});
  const auto ensemble = [&](const std::string& out, bool resume) {
    std::vector<std::string> a = argv;
    a.push_back(out);
    if (resume) a.push_back("--resume");
    return a;
  };
  const std::string whole = base + "/whole", out = full + "/out";
  ASSERT_EQ(test::run(ensemble(whole, false)).exit_code, 0);
  // Room for the two lock files (a page each once they hold a pid) and about half the journal.
  const std::vector<std::string> lines = lines_of(test::read_file(whole + "/journal.jsonl"));
  ASSERT_EQ(lines.size(), 26u);
  // Records differ in length (a self pair's, 0 by definition, is short): size by their mean.
  const std::size_t page = std::size_t(sysconf(_SC_PAGESIZE));
  const std::size_t journal_size = test::read_file(whole + "/journal.jsonl").size();
  const std::size_t record = (journal_size - lines[0].size() - 1) / 25;
  const std::size_t half = lines[0].size() + 13 * record;
  const std::size_t size = 2 * page + (half + page - 1) / page * page;
  ASSERT_LT(size - 2 * page, journal_size) << "the tmpfs would hold the whole journal";
  ASSERT_EQ(umount(full.c_str()), 0);
  ASSERT_EQ(mount("tmpfs", full.c_str(), "tmpfs", 0, ("size=" + std::to_string(size)).c_str()), 0) << std::strerror(errno);

  const test::CommandResult failed = test::run(ensemble(out, false));
  expect_clean_failure(failed, out + "/journal.jsonl", "cannot write the journal", "disk full");
  // Every whole line is a header or a record; only the last may be cut (where the space ended).
  const std::string journal = test::read_file(out + "/journal.jsonl");
  std::vector<std::string> written = lines_of(journal);
  if (!journal.empty() && journal.back() != '\n') written.pop_back();
  ASSERT_GE(written.size(), 2u);
  ASSERT_LT(written.size(), 26u);
  for (const std::string& l : written) EXPECT_TRUE(nlohmann::json::accept(l)) << l;
  EXPECT_FALSE(test::file_exists(out + "/G.csv"));
  std::printf("a %zu-byte file system held %zu of 25 pairs: %s", size, written.size() - 1, failed.out.c_str());

  ASSERT_EQ(mount("tmpfs", full.c_str(), "tmpfs", MS_REMOUNT, "size=1m"), 0) << std::strerror(errno);
  const test::CommandResult resumed = test::run(ensemble(out, true));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  const auto s = nlohmann::json::parse(test::read_file(out + "/summary.json"));
  EXPECT_EQ(s["pairs"]["resumed"].get<std::size_t>(), written.size() - 1);
  for (const char* name : {"G.csv", "G_all.csv", "RMSD.csv", "unmapped_fraction.csv", "G_sym.csv"})
    EXPECT_EQ(test::read_file(whole + "/" + name), test::read_file(out + "/" + name)) << name;
}

// A journal that cannot be written or synced says so at once, naming the file and the system's
// reason, instead of dropping the pair silently: /dev/full refuses the header's bytes (ENOSPC),
// /dev/null takes them but cannot fsync them (EINVAL: a character device has nothing to sync).
TEST(Robustness, JournalWriteOrFsyncFailureNamesTheFileAndTheReason) {
  const nlohmann::json header = {
      {"surfdiff_journal", 1}, {"members", nlohmann::json::array()}, {"parameters", nlohmann::json::object()}};
  expect_input_error([&] { Journal("/dev/full", header, false); }, "/dev/full",
                     "cannot write the journal (" + std::string(std::strerror(ENOSPC)) + ": disk full)");
  expect_input_error([&] { Journal("/dev/null", header, false); }, "/dev/null",
                     "cannot fsync the journal (" + std::string(std::strerror(EINVAL)) + ")");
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
