// The paper's Table 1 per dataset and spacing: phase times of cold and cached pair comparisons.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/bench_support.hpp"

namespace surfdiff::ocl {
class Context;
}

namespace surfdiff::bench {

struct PairTableOptions {
  int repeats = 5;  // cold and cached runs per pair
};

struct PairTableRow {
  std::string dataset;
  float spacing = 1.0f;
  std::size_t members = 0, pairs = 0;
  Stats voxels, vertices;                              // #Vox, #V (source mesh)
  Stats t_vol, t_mesh, t_gvf, t_map, t_sub, t_back, t_meas, t_sum;  // cold, ms
  Stats cached_pair;      // t_gvf + t_map + t_sub + t_back + t_meas with both members cached, ms
  Stats cold_seven;       // all seven phases, cold (= t_sum), ms
  double D_phi = 0, D_sign = 0, G = 0;  // of the first pair (for the record)
  nlohmann::json json() const;
};

// Runs every pair of the dataset `repeats` times cold (member products recomputed) and
// `repeats` times cached; the first cold run of the first pair is a warm-up, not counted.
PairTableRow run_pair_table(const Dataset& d, float spacing, const PairTableOptions& o,
                            const ocl::Context* ctx);

// Prints rows in the paper's layout, with its Table 1 rows for reference.
void print_pair_table(const std::vector<PairTableRow>& rows);

}  // namespace surfdiff::bench
