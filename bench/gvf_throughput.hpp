// GVF iteration throughput next to a memory-bandwidth triad, a plain serial loop and ITK's filter.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace surfdiff::ocl {
class Context;
}

namespace surfdiff::bench {

struct GvfThroughputOptions {
  int iterations = 50;
  int repeats = 7;
  float spacing = 1.0f;      // the CALB pair lattice at this spacing (1 Å: 72×76×80)
  std::string itk_binary;    // surfdiff_bench_itk; empty: skip ITK
  std::string scratch;       // where the ITK input file goes
};

// Results as JSON (also printed): triad GB/s, device GVF voxel-iterations/s and GB/s, the
// plain single-thread loop, ITK, and the ratios the issue asks for.
nlohmann::json run_gvf_throughput(const GvfThroughputOptions& o, const ocl::Context& ctx);

}  // namespace surfdiff::bench
