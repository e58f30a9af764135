// summary.json: what a run reports beside its matrices. One writer for the single-process run,
// MPI rank 0 and `surfdiff merge`; each passes the counts and keys it keeps.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "graph/journal.hpp"  // for PairRecord

namespace surfdiff {

struct SummaryContent {
  std::vector<std::string> members, paths;  // labels and structure files, in member order
  nlohmann::json pairs = nlohmann::json::object();  // the run's pair counts; "failed" is added
  nlohmann::json parameters;                        // the journal header's
  nlohmann::json extra = nlohmann::json::object();  // the run's own keys; objects merge key by key
};

// Writes DIR/summary.json (atomically): "members", "paths", "pairs" (content.pairs and "failed",
// the records not ok), "failures" (source and target labels and the error of each, in records
// order), "parameters", "descriptors" (PairRecord::descriptor_names()), then content.extra's
// keys: an object under a key already there is merged into it key by key, any other value
// replaces it.
void write_summary(const std::string& dir, const SummaryContent& content, const std::vector<PairRecord>& records);

}  // namespace surfdiff
