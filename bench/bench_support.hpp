// Shared pieces of the benchmarks: statistics over repeats, datasets, a precomputed potential.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "graph/pair_chain.hpp"  // for MemberProducts, PairOptions

namespace surfdiff::bench {

double now_ms();

// min, max and median of repeated measurements.
struct Stats {
  double min = 0, max = 0, median = 0;
  static Stats of(std::vector<double> v);
  std::string text(int decimals = 0) const;  // "min–max (median)"
  nlohmann::json json() const;
};

// One row of the Table-1-style benchmark: pairs of one dataset at one spacing.
struct Dataset {
  std::string name;
  std::vector<std::string> files;                      // members (paths)
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  // (source, target) indices into files
};

// The shared data directory (SURFDIFF_SHARED_DATA at build time, or $SURFDIFF_DATA).
std::string data_dir();
// CALB (1tca → MD frame 2050), TIM (members onto 4mkn, `tim_pairs` of them), adk open → closed.
std::vector<Dataset> benchmark_datasets(std::size_t tim_pairs);
// All 17 TIM files.
std::vector<std::string> tim_files();

// A screened Coulomb potential (SPEC §9, option 3) from formal charges of the ionisable side
// chains (Asp, Glu −1; Lys, Arg +1, split over the charged atoms), tabulated once per member on
// a grid of `spacing` Å around it: what an APBS map provides in the paper's setting, so t_meas
// samples a grid rather than summing over atoms.
std::shared_ptr<const ScalarAttribute> formal_charge_potential(const Structure& s, float spacing = 1.0f);

// The pair options of the benchmarks at spacing Δ (refinement on, SPEC defaults otherwise).
PairOptions benchmark_options(float spacing);

// Reads one structure (first model) with the default structure options.
Structure read_member(const std::string& path);

}  // namespace surfdiff::bench
