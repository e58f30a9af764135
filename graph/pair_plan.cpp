#include "graph/pair_plan.hpp"

#include <algorithm>
#include <filesystem>

#include "nodes/error.hpp"

namespace surfdiff {

PairPlan::PairPlan(std::vector<PairTask> planned, const std::function<bool(const PairTask&)>& owns,
                   const Journal* journal)
    : owned_(std::move(planned)) {
  if (owns) owned_.erase(std::remove_if(owned_.begin(), owned_.end(), [&](const PairTask& t) { return !owns(t); }),
                         owned_.end());
  if (journal)
    for (const PairRecord& r : journal->recorded()) add(r);
  resumed_ = done_.size();
  for (const PairTask& t : owned_)
    if (!is_done(t)) pending_.push_back(t);
}

bool PairPlan::add(const PairRecord& r) {
  if (!done_pairs_.insert({r.source, r.target}).second) return false;
  done_.push_back(r);
  return true;
}

RunOutputs open_run_outputs(const std::string& dir, const std::string& journal_file, bool matrices,
                            const nlohmann::json& header, bool resume) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir, "cannot create output directory (" + ec.message() + ")");
  RunOutputs out;
  out.locks = lock_outputs(dir, journal_file, matrices);  // one writer per output
  if (!journal_file.empty()) out.journal = std::make_unique<Journal>(dir + "/" + journal_file, header, resume);
  return out;
}

}  // namespace surfdiff
