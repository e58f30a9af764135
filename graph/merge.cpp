#include "graph/merge.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "graph/matrix_output.hpp"
#include "graph/residue_output.hpp"
#include "graph/output_lock.hpp"
#include "graph/summary_file.hpp"
#include "nodes/error.hpp"

namespace surfdiff {

using nlohmann::json;
namespace fs = std::filesystem;

JournalContents read_journal(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the journal");
  JournalContents j;
  j.path = path;
  std::string line;
  if (!std::getline(in, line)) throw InputError(path, "empty file, not a surfdiff journal");
  j.header = parse_journal_header(line, path);
  std::vector<std::string> lines;
  while (std::getline(in, line))
    if (!line.empty()) lines.push_back(line);
  const bool ends_cleanly = [&] {
    std::ifstream tail(path, std::ios::binary | std::ios::ate);
    if (tail.tellg() <= 0) return true;
    tail.seekg(-1, std::ios::end);
    return tail.get() == '\n';
  }();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    try {
      const json parsed = json::parse(lines[i]);
      if (!is_member_line(parsed)) j.records.push_back(pair_record_from_json(parsed));
    } catch (const std::exception&) {
      if (i + 1 == lines.size() && !ends_cleanly) break;  // torn by a kill: that pair is unfinished
      throw InputError(path, "line " + std::to_string(i + 2) + " is not a pair record");
    }
  }
  const std::size_t n = j.header["members"].size();
  for (const PairRecord& r : j.records)
    if (r.source >= n || r.target >= n)
      throw InputError(path, "a record names member " + std::to_string(std::max(r.source, r.target)) + " of " +
                                 std::to_string(n));
  return j;
}

std::vector<std::string> find_shard_journals(const std::vector<std::string>& inputs) {
  static const std::regex shard_name(R"(journal\.shard[0-9]+-of-[0-9]+\.jsonl)");
  std::vector<std::string> out;
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(in, ec))
        if (e.is_regular_file() && std::regex_match(e.path().filename().string(), shard_name))
          found.push_back(e.path().string());
      if (ec) throw InputError(in, "cannot list the directory (" + ec.message() + ")");
      if (found.empty()) throw InputError(in, "no shard journals (journal.shardK-of-N.jsonl) in this directory");
      std::sort(found.begin(), found.end());
      out.insert(out.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(in, ec)) {
      out.push_back(in);
    } else {
      throw InputError(in, "no such journal file or directory");
    }
  }
  return out;
}

std::vector<PairTask> planned_pairs(const json& header) {
  const json& p = header.at("parameters");
  EnsembleOptions o;
  const std::string sel = p.value("pairs", std::string("all"));
  if (sel == "all") o.pairs = PairSelection::All;
  else if (sel == "upper") o.pairs = PairSelection::Upper;
  else if (sel == "against") o.pairs = PairSelection::Against, o.against = p.value("against", std::size_t(0));
  else throw InputError("journal", "unknown pair selection '" + sel + "' in the header");
  return plan_pairs(header.at("members").size(), o);
}

void write_ensemble_outputs(const std::string& dir, const json& header, const std::vector<PairRecord>& records,
                            const json& extra) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, "cannot create output directory (" + ec.message() + ")");
  std::vector<std::string> labels, paths;
  for (const json& m : header.at("members")) {
    labels.push_back(m.at("label").get<std::string>());
    paths.push_back(m.value("path", std::string()));
  }
  std::vector<PairRecord> sorted = records;
  std::sort(sorted.begin(), sorted.end(), [](const PairRecord& a, const PairRecord& b) {
    return a.source != b.source ? a.source < b.source : a.target < b.target;
  });
  write_matrices(dir, labels, sorted);
  // MPI ranks write their pairs' residue files into this directory; shards' stay in theirs.
  if (header.at("parameters").value("pairs", std::string()) == "against") write_residue_tables(dir, labels);
  SummaryContent summary;
  summary.members = labels;
  summary.paths = paths;
  const std::size_t planned = planned_pairs(header).size();
  summary.pairs = {{"planned", planned}, {"recorded", sorted.size()}, {"complete", sorted.size() >= planned}};
  summary.parameters = header.at("parameters");
  summary.extra = extra;
  write_summary(dir, summary, sorted);
}

namespace {
std::string pair_name(const json& header, const PairTask& t) {
  const json& m = header.at("members");
  return m[t.source].at("label").get<std::string>() + " -> " + m[t.target].at("label").get<std::string>();
}
std::string listed(const std::vector<std::string>& items, std::size_t cap) {
  std::string s;
  for (std::size_t i = 0; i < items.size() && i < cap; ++i) s += (i ? ", " : "") + items[i];
  if (items.size() > cap) s += ", and " + std::to_string(items.size() - cap) + " more";
  return s;
}

// Every journal has the first one's members and parameters.
void check_one_header(const std::vector<JournalContents>& journals) {
  const JournalContents& first = journals.front();
  for (const JournalContents& j : journals) {
    if (j.header.at("members") != first.header.at("members"))
      throw InputError(j.path, "written for other members than " + first.path + "; cannot merge");
    if (j.header.at("parameters") != first.header.at("parameters"))
      throw InputError(j.path, "written with other parameters than " + first.path + "; cannot merge");
  }
}

// Which journals (indices) hold each pair.
using Holders = std::map<std::pair<std::size_t, std::size_t>, std::vector<std::size_t>>;

// The journals' records, the first of each pair, in journal and file order; `holders` filled.
std::vector<PairRecord> distinct_records(const std::vector<JournalContents>& journals, Holders& holders) {
  std::vector<PairRecord> records;
  for (std::size_t k = 0; k < journals.size(); ++k)
    for (const PairRecord& r : journals[k].records) {
      auto& h = holders[{r.source, r.target}];
      if (h.empty()) records.push_back(r);
      h.push_back(k);
    }
  return records;
}

// Throws InputError(where, ...) unless the journals hold every planned pair exactly once and
// nothing else: the missing pairs first, then the duplicated, then the unplanned.
void check_every_pair_once(const std::vector<JournalContents>& journals, const Holders& holders,
                           const std::vector<PairTask>& plan, const std::string& where, std::size_t cap) {
  const json& header = journals.front().header;
  const std::size_t n = header.at("members").size();
  std::vector<char> planned(n * n, 0);
  std::vector<std::string> missing, duplicated, unplanned;
  for (const PairTask& t : plan) {
    planned[t.source * n + t.target] = 1;
    if (!holders.count({t.source, t.target})) missing.push_back(pair_name(header, t));
  }
  for (const auto& [st, h] : holders) {
    const PairTask t{st.first, st.second};
    if (!planned[t.source * n + t.target]) unplanned.push_back(pair_name(header, t));
    if (h.size() > 1) {
      std::string in;
      for (std::size_t k : h) in += (in.empty() ? "" : " and ") + fs::path(journals[k].path).filename().string();
      duplicated.push_back(pair_name(header, t) + " (in " + in + ")");
    }
  }
  if (!missing.empty())
    throw InputError(where, std::to_string(missing.size()) + " of " + std::to_string(plan.size()) +
                                " pairs missing from the shard journals: " + listed(missing, cap));
  if (!duplicated.empty())
    throw InputError(where, std::to_string(duplicated.size()) + " pairs recorded more than once: " + listed(duplicated, cap));
  if (!unplanned.empty())
    throw InputError(where, std::to_string(unplanned.size()) + " recorded pairs are not in the plan: " +
                                listed(unplanned, cap));
}

// Where the merged outputs go: o.output, else the first input directory (a file's directory).
std::string merge_output(const std::vector<std::string>& inputs, const MergeOptions& o) {
  if (!o.output.empty()) return o.output;
  std::error_code ec;
  std::string out = fs::is_directory(inputs.front(), ec) ? inputs.front() : fs::path(inputs.front()).parent_path().string();
  return out.empty() ? "." : out;
}

// summary.json's keys of a merge: each journal's pair count, and the pairs' own time summed.
json merged_from(const std::vector<JournalContents>& journals) {
  json shards = json::array();
  double t_sum = 0;
  for (const JournalContents& j : journals) {
    shards.push_back({{"journal", fs::path(j.path).filename().string()}, {"pairs", j.records.size()}});
    for (const PairRecord& r : j.records) t_sum += r.t_sum;
  }
  return {{"merged_from", shards}, {"pair_time_s", t_sum / 1000.0}};
}

}  // namespace

MergeSummary merge_shards(const std::vector<std::string>& inputs, const MergeOptions& o) {
  if (inputs.empty()) throw InputError("merge", "no shard directories given");
  MergeSummary sum;
  sum.journals = find_shard_journals(inputs);
  std::vector<JournalContents> journals;
  for (const std::string& p : sum.journals) journals.push_back(read_journal(p));
  check_one_header(journals);
  const json& header = journals.front().header;
  Holders holders;
  const std::vector<PairRecord> records = distinct_records(journals, holders);
  const std::vector<PairTask> plan = planned_pairs(header);
  check_every_pair_once(journals, holders, plan, inputs.front(), o.max_listed);

  sum.output = merge_output(inputs, o);
  const OutputLock lock(sum.output, "matrices");  // one writer of the matrices per directory
  sum.planned = plan.size();
  sum.merged = records.size();
  for (const PairRecord& r : records) sum.failed += !r.ok;
  write_ensemble_outputs(sum.output, header, records, merged_from(journals));
  return sum;
}

}  // namespace surfdiff
