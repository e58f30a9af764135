// Faults during a run: full or read-only output, signals and --resume, one writer per
// output directory, a journal that cannot be written. (Bad input: test_robustness.cpp.)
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
using test::lines_of;
namespace fs = std::filesystem;
using test::cli;
using test::expect_clean_failure;
using test::files_in;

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
  // Two devices: the interrupted run died in PoCL 3.1's pocl_release_dlhandle_cache assertion
  // until launches wider than any before of their kernel were made alone (opencl/pocl_launches).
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
