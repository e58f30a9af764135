// Which pairs a run computes: planned → owned by this process → done (in the journal) → pending.
// Written once for the single-process run, shards (EnsembleOptions::owns) and MPI rank 0.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "graph/journal.hpp"         // for Journal, PairRecord
#include "graph/output_lock.hpp"     // for OutputLock
#include "graph/stage_messages.hpp"  // for PairTask

namespace surfdiff {

class PairPlan {
public:
  PairPlan() = default;
  // planned: the run's pairs in plan order (plan_pairs); owns: which of them this process
  // computes (all when unset); journal: the records already finished (none when null).
  PairPlan(std::vector<PairTask> planned, const std::function<bool(const PairTask&)>& owns, const Journal* journal);

  // The planned pairs this process owns, in plan order (what summary.json counts as planned).
  const std::vector<PairTask>& owned() const { return owned_; }
  // The records done: the journal's (the first of each pair, in file order), then each add().
  const std::vector<PairRecord>& done() const { return done_; }
  // How many of done() came from the journal.
  std::size_t resumed() const { return resumed_; }
  // The owned pairs that were not done when the plan was made, in plan order.
  const std::vector<PairTask>& pending() const { return pending_; }

  bool is_done(const PairTask& t) const { return done_pairs_.count({t.source, t.target}) != 0; }
  // Records r as done; false (and nothing changes) when its pair already is.
  bool add(const PairRecord& r);

private:
  std::vector<PairTask> owned_, pending_;
  std::vector<PairRecord> done_;
  std::size_t resumed_ = 0;
  std::set<std::pair<std::size_t, std::size_t>> done_pairs_;
};

// What a run writes into its output directory, opened as it starts: the directory created, its
// locks taken (lock_outputs: the journal file's, and the matrices' when `matrices`) and the
// journal opened with `header` (none when journal_file is empty; resume as Journal's).
struct RunOutputs {
  std::vector<std::unique_ptr<OutputLock>> locks;
  std::unique_ptr<Journal> journal;
};
RunOutputs open_run_outputs(const std::string& dir, const std::string& journal_file, bool matrices,
                            const nlohmann::json& header, bool resume);

}  // namespace surfdiff
