#include "graph/summary_file.hpp"

#include "nodes/atomic_file.hpp"

namespace surfdiff {

using nlohmann::json;

void write_summary(const std::string& dir, const SummaryContent& c, const std::vector<PairRecord>& records) {
  json failures = json::array();
  std::size_t failed = 0;
  for (const PairRecord& r : records)
    if (!r.ok) {
      ++failed;
      failures.push_back({{"source", c.members.at(r.source)}, {"target", c.members.at(r.target)}, {"error", r.error}});
    }
  json pairs = c.pairs;
  pairs["failed"] = failed;
  json summary = {
      {"members", c.members},
      {"paths", c.paths},
      {"pairs", pairs},
      {"failures", failures},
      {"parameters", c.parameters},
      {"descriptors", PairRecord::descriptor_names()},
  };
  for (const auto& [k, v] : c.extra.items()) {
    if (summary.contains(k) && summary[k].is_object() && v.is_object()) summary[k].update(v);
    else summary[k] = v;
  }
  write_file_atomically(dir + "/summary.json", summary.dump(2) + "\n");
}

}  // namespace surfdiff
