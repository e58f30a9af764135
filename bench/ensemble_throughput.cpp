#include "bench/ensemble_throughput.hpp"

#include <cstdio>
#include <filesystem>
#include <map>

#include "bench/bench_support.hpp"
#include "graph/ensemble.hpp"
#include "opencl/context.hpp"

namespace surfdiff::bench {

nlohmann::json run_ensemble_throughput(const EnsembleThroughputOptions& o,
                                       std::shared_ptr<ocl::Context> ctx) {
  std::vector<std::string> files = tim_files();
  files.resize(std::min(files.size(), o.members));
  std::vector<Structure> members;
  std::map<std::string, std::shared_ptr<const ScalarAttribute>> phi;
  // Inputs and their potential maps are ready before the run (as APBS maps would be).
  for (const std::string& f : files) {
    members.push_back(read_member(f));
    phi[members.back().label] = formal_charge_potential(members.back());
  }
  EnsembleOptions eo;
  eo.pair = benchmark_options(o.spacing);
  eo.threads = o.threads;
  eo.progress = false;
  eo.attribute = [&phi](const Structure& s) { return phi.at(s.label); };
  std::filesystem::remove_all(o.out_dir);
  EnsembleGraph g(std::move(members), eo, o.out_dir, std::move(ctx));
  const EnsembleSummary s = g.run();
  std::size_t bad = 0;
  for (const PairRecord& r : g.records()) bad += !r.ok;
  nlohmann::json j = {{"members", files.size()},     {"spacing", o.spacing},
                      {"pairs", s.computed},         {"failed", bad},
                      {"wall_s", s.wall_s},          {"pairs_per_s", s.pairs_per_s},
                      {"peak_rss_mb", s.peak_rss_mb}, {"threads", s.threads},
                      {"peak_in_flight", s.peak_in_flight}};
  std::printf("\nEnsemble: TIM %zux%zu at %.2f A: %zu pairs (%zu failed) in %.1f s = %.2f pairs/s, peak RSS %.0f MB, %d chains\n",
              files.size(), files.size(), o.spacing, s.computed, bad, s.wall_s, s.pairs_per_s,
              s.peak_rss_mb, s.threads);
  return j;
}

}  // namespace surfdiff::bench
