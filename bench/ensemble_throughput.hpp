// Ensemble throughput: the TIM N×N matrix through the EnsembleGraph, pairs/s and peak RSS.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace surfdiff::ocl {
class Context;
}

namespace surfdiff::bench {

struct EnsembleThroughputOptions {
  float spacing = 1.0f;
  std::size_t members = 17;   // the first N TIM files
  int threads = 0;            // pair chains at once; 0 = all cores
  std::string out_dir;        // matrices, journal
};

// Runs in this process; peak RSS is this process's VmHWM (run it in a fresh process).
nlohmann::json run_ensemble_throughput(const EnsembleThroughputOptions& o,
                                       std::shared_ptr<ocl::Context> ctx);

}  // namespace surfdiff::bench
