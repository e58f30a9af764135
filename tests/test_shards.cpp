// Shards and merge: pair ids and tiles, four shards merged = one run, missing/duplicated pairs, resume.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <list>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "graph/merge.hpp"
#include "graph/shard.hpp"
#include "nodes/descriptor_table.hpp"
#include "nodes/error.hpp"
#include "test_support.hpp"

using namespace surfdiff;
namespace fs = std::filesystem;

namespace {

std::set<std::pair<std::size_t, std::size_t>> as_set(const std::vector<PairTask>& v) {
  std::set<std::pair<std::size_t, std::size_t>> s;
  for (const PairTask& t : v) s.insert({t.source, t.target});
  return s;
}

// Every matrix descriptor of nodes/descriptor_table.hpp.
const std::vector<std::string>& kMatrices = matrix_descriptor_names();

// Every matrix CSV (and its symmetrised copy) of a and b, byte for byte.
void expect_same_matrices(const std::string& a, const std::string& b) {
  for (const std::string& m : kMatrices)
    for (const std::string& suffix : {std::string(""), std::string("_sym")}) {
      const std::string name = m + suffix + ".csv";
      ASSERT_TRUE(test::file_exists(b + "/" + name)) << b << "/" << name;
      EXPECT_EQ(test::read_file(a + "/" + name), test::read_file(b + "/" + name)) << name;
    }
}

std::string script() { return std::string(SURFDIFF_SOURCE_DIR) + "/scripts/slurm_array.sh"; }

// One array task of scripts/slurm_array.sh, as Slurm would start it.
test::CommandResult slurm_task(std::size_t k, std::size_t n, const std::string& out, const std::vector<std::string>& inputs) {
  std::vector<std::string> argv = {"/usr/bin/env", "SURFDIFF=" + test::surfdiff_binary(),
                                   "SLURM_ARRAY_TASK_ID=" + std::to_string(k), "SLURM_ARRAY_TASK_MIN=1",
                                   "SLURM_ARRAY_TASK_COUNT=" + std::to_string(n), "SLURM_CPUS_PER_TASK=2",
                                   "/bin/bash", script(), "task", out};
  argv.insert(argv.end(), inputs.begin(), inputs.end());
  argv.insert(argv.end(), {"--", "--spacing", "1.5"});
  return test::run(argv);
}

test::CommandResult merge(std::vector<std::string> args) {
  args.insert(args.begin(), {test::surfdiff_binary(), "merge"});
  return test::run(args);
}

std::size_t record_lines(const std::string& journal) {
  const std::string j = test::read_file(journal);
  return std::size_t(std::count(j.begin(), j.end(), '\n')) - 1;
}

}  // namespace

TEST(Shards, ParseShardAcceptsKOfNAndRejectsTheRest) {
  const ShardSpec s = parse_shard("3/16");
  EXPECT_EQ(s.index, 3u);
  EXPECT_EQ(s.count, 16u);
  EXPECT_EQ(shard_journal_name(s), "journal.shard3-of-16.jsonl");
  for (const char* bad : {"0/4", "5/4", "4", "1/0", "a/4", "1/4x", "-1/4", "", "/", "1//4"})
    EXPECT_THROW(parse_shard(bad), InputError) << bad;
  try {
    parse_shard("5/4");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--shard"), std::string::npos) << e.what();
  }
}

TEST(Shards, ShardsPartitionThePlanInContiguousIdRanges) {
  for (PairSelection sel : {PairSelection::All, PairSelection::Upper, PairSelection::Against})
    for (std::size_t members : {2u, 7u, 15u, 40u})
      for (std::size_t n : {1u, 3u, 4u, 16u}) {
        EnsembleOptions o;
        o.pairs = sel;
        o.against = 1;
        const std::vector<PairTask> plan = plan_pairs(members, o);
        std::vector<PairTask> joined;
        for (std::size_t k = 1; k <= n; ++k) {
          const std::vector<PairTask> part = shard_pairs({k, n}, members, o);
          // Sizes differ by at most one pair: balanced.
          EXPECT_LE(part.size(), plan.size() / n + 1);
          EXPECT_GE(part.size(), plan.size() / n);
          const auto owns = shard_owner({k, n}, members, o);
          const auto mine = as_set(part);
          for (const PairTask& t : plan) EXPECT_EQ(owns(t), mine.count({t.source, t.target}) == 1);
          joined.insert(joined.end(), part.begin(), part.end());
        }
        // The concatenation in shard order is the plan itself: disjoint, complete, contiguous.
        ASSERT_EQ(joined.size(), plan.size());
        for (std::size_t i = 0; i < plan.size(); ++i)
          EXPECT_TRUE(joined[i].source == plan[i].source && joined[i].target == plan[i].target) << i;
      }
}

TEST(Shards, TilesCoverThePairsAndTheDealerHandsEachOutOnceKeepingRows) {
  EnsembleOptions o;
  const std::size_t members = 15, size = 4;
  std::vector<PairTask> plan = plan_pairs(members, o);
  plan.erase(plan.begin() + 10, plan.begin() + 30);  // as if a journal held some pairs already
  const std::vector<Tile> tiles = make_tiles(plan, members, size);
  EXPECT_EQ(tiles.size(), 16u);  // 4 × 4 blocks, none empty
  std::size_t total = 0;
  for (const Tile& t : tiles)
    for (const PairTask& p : t.pairs) {
      EXPECT_EQ(p.source / size, t.row);
      EXPECT_EQ(p.target / size, t.column);
      ++total;
    }
  EXPECT_EQ(total, plan.size());
  EXPECT_THROW(make_tiles(plan, members, 0), InputError);

  TileDealer dealer(tiles, 3);
  std::set<std::pair<std::size_t, std::size_t>> dealt;
  std::map<std::size_t, std::vector<std::size_t>> rows_of;  // worker → rows in the order received
  Tile t;
  for (std::size_t round = 0; dealer.tiles_left() > 0; ++round) {
    const std::size_t w = round % 3;
    ASSERT_TRUE(dealer.next(w, t));
    EXPECT_TRUE(dealt.insert({t.row, t.column}).second) << "tile dealt twice";
    rows_of[w].push_back(t.row);
  }
  EXPECT_FALSE(dealer.next(0, t));
  EXPECT_EQ(dealt.size(), tiles.size());
  EXPECT_EQ(dealer.pairs_left(), 0u);
  // Workers start on different rows and stay on a row until it is used up.
  EXPECT_EQ(std::set<std::size_t>({rows_of[0][0], rows_of[1][0], rows_of[2][0]}).size(), 3u);
  for (auto& [w, rows] : rows_of)
    for (std::size_t i = 1; i < rows.size(); ++i)
      if (rows[i] != rows[i - 1]) {
        const std::size_t left_in_row = std::size_t(std::count_if(rows.begin() + long(i), rows.end(),
                                                                  [&](std::size_t r) { return r == rows[i - 1]; }));
        EXPECT_EQ(left_in_row, 0u) << "worker " << w << " left row " << rows[i - 1] << " and came back";
      }
}

TEST(Shards, FourShardsMergedEqualOneRunAndMergeIsIdempotentAndStrict) {
  const std::string base = test::scratch_dir("shards_zf");
  const std::vector<std::string> inputs = {test::data("zinc_fingers")};
  const std::string whole = base + "/whole", sharded = base + "/sharded";
  auto r = test::run({test::surfdiff_binary(), "ensemble", inputs[0], "-o", whole, "--spacing", "1.5", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.out;

  // The four array tasks of scripts/slurm_array.sh, all writing into one directory.
  std::size_t total = 0;
  for (std::size_t k = 1; k <= 4; ++k) {
    r = slurm_task(k, 4, sharded, inputs);
    ASSERT_EQ(r.exit_code, 0) << r.out;
    total += record_lines(sharded + "/journal.shard" + std::to_string(k) + "-of-4.jsonl");
  }
  EXPECT_EQ(total, 225u);
  EXPECT_FALSE(test::file_exists(sharded + "/G.csv"));  // a shard writes its journal only

  r = merge({sharded});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  expect_same_matrices(whole, sharded);
  const auto s = nlohmann::json::parse(test::read_file(sharded + "/summary.json"));
  EXPECT_EQ(s["pairs"]["planned"].get<int>(), 225);
  EXPECT_EQ(s["pairs"]["recorded"].get<int>(), 225);
  EXPECT_TRUE(s["pairs"]["complete"].get<bool>());
  EXPECT_EQ(s["merged_from"].size(), 4u);
  EXPECT_EQ(s["members"], nlohmann::json::parse(test::read_file(whole + "/summary.json"))["members"]);

  // Merging again (into the same and into another directory) gives byte-identical outputs.
  std::map<std::string, std::string> first;
  for (const auto& e : fs::directory_iterator(sharded))  // not the journals nor the runs' .surfdiff-*.lock files
    if (e.path().extension() != ".jsonl" && e.path().extension() != ".lock")
      first[e.path().filename().string()] = test::read_file(e.path().string());
  EXPECT_EQ(first.size(), 2 * kMatrices.size() + 1);  // a CSV and its _sym copy per descriptor, summary.json
  r = merge({sharded});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = merge({sharded, "-o", base + "/again"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const auto& [name, text] : first) {
    EXPECT_EQ(test::read_file(sharded + "/" + name), text) << name;
    EXPECT_EQ(test::read_file(base + "/again/" + name), text) << name;
  }

  // One shard missing: refused, with the missing pairs named (capped list).
  const std::string three = base + "/three";
  fs::create_directories(three);
  for (int k : {1, 2, 4})
    fs::copy_file(sharded + "/journal.shard" + std::to_string(k) + "-of-4.jsonl",
                  three + "/journal.shard" + std::to_string(k) + "-of-4.jsonl");
  const std::vector<PairTask> missing = shard_pairs({3, 4}, 15, EnsembleOptions{});
  r = merge({three});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find(std::to_string(missing.size()) + " of 225 pairs missing"), std::string::npos) << r.out;
  const auto labels = s["members"];
  const std::string first_missing =
      labels[missing[0].source].get<std::string>() + " -> " + labels[missing[0].target].get<std::string>();
  EXPECT_NE(r.out.find(first_missing), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("and " + std::to_string(missing.size() - 10) + " more"), std::string::npos) << r.out;
  EXPECT_FALSE(test::file_exists(three + "/G.csv"));

  // A shard given twice (its journal in two directories): refused as duplicated pairs.
  r = merge({sharded, three});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("recorded more than once"), std::string::npos) << r.out;

  // A shard of a run with other parameters: refused by the header check.
  const std::string other = base + "/other";
  fs::create_directories(other);
  for (int k : {1, 2, 4}) fs::copy_file(three + "/journal.shard" + std::to_string(k) + "-of-4.jsonl",
                                        other + "/journal.shard" + std::to_string(k) + "-of-4.jsonl");
  std::string j3 = test::read_file(sharded + "/journal.shard3-of-4.jsonl");
  const std::size_t at = j3.find("\"spacing\":1.5");
  ASSERT_NE(at, std::string::npos);
  j3.replace(at, 13, "\"spacing\":2.0");
  test::write_file(other + "/journal.shard3-of-4.jsonl", j3);
  r = merge({other});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("other parameters"), std::string::npos) << r.out;

  // Nothing to merge.
  r = merge({base + "/nowhere"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("nowhere"), std::string::npos) << r.out;
}

TEST(Shards, AShardCutShortResumesItsOwnJournal) {
  const std::string base = test::scratch_dir("shards_resume");
  const std::vector<std::string> members = {test::data("zinc_fingers/1ard.pdb"), test::data("zinc_fingers/1znf.pdb"),
                                            test::data("zinc_fingers/2drp1.pdb"), test::data("zinc_fingers/5znf.pdb"),
                                            test::data("zinc_fingers/1zaa1.pdb")};
  const std::string whole = base + "/whole", sharded = base + "/sharded";
  std::vector<std::string> argv = {test::surfdiff_binary(), "ensemble"};
  argv.insert(argv.end(), members.begin(), members.end());
  argv.insert(argv.end(), {"--spacing", "1.5", "--quiet", "-o"});
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = argv;
    a.insert(a.end(), extra.begin(), extra.end());
    return test::run(a);
  };
  auto r = with({whole});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* k : {"1/2", "2/2"}) {
    r = with({sharded, "--shard", k});
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  // Cut shard 2's journal as a SIGKILL would (a prefix of whole lines plus a torn line).
  const std::string j2 = sharded + "/journal.shard2-of-2.jsonl";
  std::istringstream in(test::read_file(j2));
  std::string line, cut;
  for (int i = 0; i < 1 + 4 && std::getline(in, line); ++i) cut += line + "\n";
  std::getline(in, line);
  cut += line.substr(0, line.size() / 2);
  test::write_file(j2, cut);
  r = merge({sharded});
  EXPECT_NE(r.exit_code, 0);  // 9 of shard 2's 13 pairs missing now
  EXPECT_NE(r.out.find("9 of 25 pairs missing"), std::string::npos) << r.out;

  r = with({sharded, "--shard", "2/2", "--resume"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("9 computed now, 4 from the journal"), std::string::npos) << r.out;
  EXPECT_EQ(record_lines(j2), 13u);
  r = merge({sharded});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  expect_same_matrices(whole, sharded);

  // Bad --shard values are refused before any work.
  r = with({base + "/bad", "--shard", "3/2"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("--shard"), std::string::npos) << r.out;
}

// The issue order visits the same pairs as plan order, and a least-recently-used cache
// computes far fewer members with it. The case of the 101-frame XTC at 1.0 A: a cache of 88,
// tiles of 8, 3 pairs in flight; this model of MemberCache gives plan order's 1171 member
// computations, what that run's summary.json counted.
TEST(Shards, IssueOrderKeepsASourceBlockCachedWhileTargetsPass) {
  EnsembleOptions o;
  o.tile = 8;
  const std::vector<PairTask> plan = plan_pairs(101, o);
  const std::vector<PairTask> issued = issue_order(plan, 88 - 8 - 3, 8);
  auto key = [](const PairTask& p) { return p.source * 1000 + p.target; };
  std::vector<std::size_t> a, b;
  for (const PairTask& p : plan) a.push_back(key(p));
  for (const PairTask& p : issued) b.push_back(key(p));
  std::sort(a.begin(), a.end()), std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
  auto computations = [](const std::vector<PairTask>& order, std::size_t capacity) {
    std::list<std::size_t> lru;
    std::size_t n = 0;
    for (const PairTask& p : order)
      for (const std::size_t m : {p.source, p.target}) {
        auto it = std::find(lru.begin(), lru.end(), m);
        if (it == lru.end()) ++n;
        else lru.erase(it);
        lru.push_front(m);
        if (lru.size() > capacity) lru.pop_back();
      }
    return n;
  };
  const std::size_t planned = computations(plan, 88), in_issue_order = computations(issued, 88);
  EXPECT_EQ(planned, 1171u);
  EXPECT_LT(in_issue_order, 4 * 101u) << "each member a few times, not once per 8 sources";
  EXPECT_GT(planned, 3 * in_issue_order) << planned << " against " << in_issue_order;
}
