// surfdiff_bench: the paper's Table 1 per dataset and spacing, GVF throughput ratios, ensemble
// throughput; printed and written as JSON (--json FILE). Not a test: speed is measured here.
//
//   surfdiff_bench [--json FILE] [--repeats N] [--spacings 1.0,1.5,0.75] [--tim-pairs N]
//                  [--device auto|cpu|gpu|N] [--skip table,gvf,ensemble]
//                  [--datasets CALB,TIM,ADK] [--ensemble-members N]
//   surfdiff_bench --ensemble-child FILE ...   (internal: the ensemble in a fresh process)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "bench/bench_support.hpp"
#include "bench/ensemble_throughput.hpp"
#include "bench/gvf_throughput.hpp"
#include "bench/pair_table.hpp"
#include "graph/ensemble.hpp"
#include "graph/heap_reuse.hpp"
#include "opencl/context.hpp"

using namespace surfdiff;
using namespace surfdiff::bench;

namespace {

struct Args {
  std::string json, device = "auto", ensemble_child;
  int repeats = 5;
  std::vector<float> spacings = {1.0f, 1.5f, 0.75f};
  std::size_t tim_pairs = 4, ensemble_members = 17;
  float ensemble_spacing = 1.0f;
  std::set<std::string> skip, datasets;  // datasets: only these (CALB, TIM, ADK); empty: all
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string part;
  while (std::getline(in, part, ',')) out.push_back(part);
  return out;
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", k.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (k == "--json") a.json = value();
    else if (k == "--device") a.device = value();
    else if (k == "--repeats") a.repeats = std::stoi(value());
    else if (k == "--tim-pairs") a.tim_pairs = std::stoul(value());
    else if (k == "--ensemble-members") a.ensemble_members = std::stoul(value());
    else if (k == "--ensemble-spacing") a.ensemble_spacing = std::stof(value());
    else if (k == "--ensemble-child") a.ensemble_child = value();
    else if (k == "--spacings") {
      a.spacings.clear();
      for (const std::string& s : split(value())) a.spacings.push_back(std::stof(s));
    } else if (k == "--datasets") {
      for (const std::string& s : split(value())) a.datasets.insert(s);
    } else if (k == "--skip") {
      for (const std::string& s : split(value())) a.skip.insert(s);
    } else {
      std::fprintf(stderr, "unknown argument %s (see the header of bench/main.cpp)\n", k.c_str());
      std::exit(2);
    }
  }
  return a;
}

std::string scratch() {
  const std::string d = std::filesystem::temp_directory_path().string() + "/surfdiff_bench_" +
                        std::to_string(getpid());
  std::filesystem::create_directories(d);
  return d;
}

// Exponent b of t ≈ a·#V^b fitted over the rows of one dataset (least squares in log-log).
double growth_exponent(const std::vector<PairTableRow>& rows, const std::string& dataset, bool cached) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const PairTableRow& r : rows) {
    if (r.dataset != dataset) continue;
    const double x = std::log(r.vertices.median);
    const double y = std::log(cached ? r.cached_pair.median : r.t_sum.median);
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
  }
  if (n < 2) return 0;
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace

int main(int argc, char** argv) {
  keep_freed_blocks_for_reuse();  // as the surfdiff command does
  const Args a = parse(argc, argv);
  std::shared_ptr<ocl::Context> ctx = ocl::Context::create(a.device);
  const std::string tmp = scratch();

  if (!a.ensemble_child.empty()) {  // the ensemble alone in this process (honest peak RSS)
    EnsembleThroughputOptions eo;
    eo.members = a.ensemble_members;
    eo.spacing = a.ensemble_spacing;
    eo.out_dir = tmp + "/ensemble";
    const nlohmann::json j = run_ensemble_throughput(eo, ctx);
    std::ofstream(a.ensemble_child) << j.dump(2) << "\n";
    std::filesystem::remove_all(tmp);
    return 0;
  }

  nlohmann::json out = {{"device", ctx->device().name}, {"repeats", a.repeats}};
  std::printf("surfdiff_bench on %s (%s)\n", ctx->device().name.c_str(), ctx->device().platform.c_str());

  // The ensemble first, in a child process, before this one holds anything large.
  if (!a.skip.count("ensemble")) {
    const std::string child_json = tmp + "/ensemble.json";
    const std::string cmd = "/proc/" + std::to_string(getpid()) + "/exe --device " + a.device +
                            " --ensemble-members " + std::to_string(a.ensemble_members) +
                            " --ensemble-spacing " + std::to_string(a.ensemble_spacing) +
                            " --ensemble-child " + child_json;
    std::fflush(stdout);
    if (std::system(cmd.c_str()) == 0) {
      std::ifstream f(child_json);
      out["ensemble"] = nlohmann::json::parse(f, nullptr, false);
    } else {
      std::printf("ensemble benchmark failed\n");
    }
  }

  if (!a.skip.count("gvf")) {
    GvfThroughputOptions go;
    go.scratch = tmp;
#ifdef SURFDIFF_BENCH_ITK
    go.itk_binary = SURFDIFF_BENCH_ITK;
#endif
    out["gvf"] = run_gvf_throughput(go, *ctx);
  }

  if (!a.skip.count("table")) {
    std::vector<PairTableRow> rows;
    nlohmann::json jr = nlohmann::json::array();
    const PairTableOptions po{a.repeats};
    for (const Dataset& d : benchmark_datasets(a.tim_pairs))
      for (float h : a.spacings) {
        if (!a.datasets.empty() && !a.datasets.count(d.name)) continue;
        std::printf("  %s at %.2f A ...\n", d.name.c_str(), h);
        std::fflush(stdout);
        rows.push_back(run_pair_table(d, h, po, ctx.get()));
        jr.push_back(rows.back().json());
      }
    print_pair_table(rows);
    out["table"] = jr;
    nlohmann::json growth;
    std::printf("\nGrowth over the spacings, t ~ #V^b:\n");
    for (const char* name : {"CALB", "TIM", "ADK"}) {
      const double bc = growth_exponent(rows, name, false), bk = growth_exponent(rows, name, true);
      growth[name] = {{"cold_t_sum", bc}, {"cached_pair", bk}};
      std::printf("  %-5s cold t_sum b = %.2f   cached 5 phases b = %.2f\n", name, bc, bk);
    }
    out["growth_exponent"] = growth;
    for (const PairTableRow& r : rows)
      if (r.dataset == "CALB" && r.spacing == 1.0f) {
        std::printf("\nTargets (CALB 1.0 A): cached 5 phases %.1f ms (<= 130), cold 7 phases %.1f ms (<= 260)\n",
                    r.cached_pair.median, r.t_sum.median);
        out["targets"] = {{"calb_cached_pair_ms", r.cached_pair.median}, {"calb_cold_sum_ms", r.t_sum.median}};
      }
  }
  if (out.contains("ensemble") && out["ensemble"].is_object())
    std::printf("Ensemble: %.2f pairs/s (>= 8.6), peak RSS %.0f MB (<= 2048)\n",
                out["ensemble"]["pairs_per_s"].get<double>(), out["ensemble"]["peak_rss_mb"].get<double>());

  if (!a.json.empty()) std::ofstream(a.json) << out.dump(2) << "\n";
  std::filesystem::remove_all(tmp);
  return 0;
}
