// Merging shard journals into one ensemble's matrices and summary.json (`surfdiff merge DIR...`).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "graph/ensemble.hpp"  // for PairTask, plan_pairs
#include "graph/journal.hpp"   // for PairRecord

namespace surfdiff {

// One journal file read back: its header line and its pair records in file order.
struct JournalContents {
  std::string path;
  nlohmann::json header;
  std::vector<PairRecord> records;
};

// Reads a journal. A torn last line (a kill in mid-write) is left out; any other line that is
// not a pair record, or a first line that is not a surfdiff journal header, throws InputError(path, ...).
JournalContents read_journal(const std::string& path);

// The shard journals named by inputs: a directory gives every journal.shard*-of-*.jsonl in it
// (sorted by name), a file is taken as it is. Throws InputError(input, ...) for an input that
// does not exist or a directory without shard journals.
std::vector<std::string> find_shard_journals(const std::vector<std::string>& inputs);

// The pairs a journal header's run plans (members and pair selection from the header).
std::vector<PairTask> planned_pairs(const nlohmann::json& header);

// Writes DIR/<descriptor>.csv, DIR/<descriptor>_sym.csv and DIR/summary.json for records of the
// run that header describes: the same matrices as a single-process run (byte for byte, given the
// same records). summary.json holds members, paths, pair counts, failures, parameters and
// descriptor names, then the keys of `extra` (objects are merged key by key; nothing in it is
// time-dependent unless extra adds it).
void write_ensemble_outputs(const std::string& dir, const nlohmann::json& header, const std::vector<PairRecord>& records,
                            const nlohmann::json& extra = nlohmann::json::object());

struct MergeOptions {
  std::string output;          // where the matrices go; "" = the first input directory
  std::size_t max_listed = 10; // pairs named in a missing/duplicated error before "and N more"
};

struct MergeSummary {
  std::vector<std::string> journals;
  std::size_t planned = 0, merged = 0, failed = 0;
  std::string output;
};

// Reads the shard journals of inputs, checks that they share one header (same members and
// parameters) and that together they hold every planned pair exactly once, then writes the
// outputs. Missing or duplicated pairs throw InputError naming them (source -> target labels,
// capped at max_listed). Idempotent: the outputs depend only on the journals' contents.
MergeSummary merge_shards(const std::vector<std::string>& inputs, const MergeOptions& o = {});

}  // namespace surfdiff
