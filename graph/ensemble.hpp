// The ensemble job on the oneTBB flow graph: all pairs of N members, bounded in flight, journaled.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tbb/flow_graph.h>

#include "graph/context_pool.hpp"
#include "graph/interrupter.hpp"
#include "graph/journal.hpp"
#include "graph/member_cache.hpp"
#include "graph/pair_chain.hpp"
#include "graph/pair_plan.hpp"
#include "graph/stage_nodes.hpp"

namespace surfdiff {

enum class PairSelection { All, Upper, Against };

struct EnsembleOptions {
  PairOptions pair;
  PairSelection pairs = PairSelection::All;
  std::size_t against = 0;         // PairSelection::Against: every member onto this one
  int threads = 0;                 // TBB worker threads for the stages (see EnsembleGraph); 0 = all cores
  std::size_t max_in_flight = 0;   // pairs between the limiter and release at most; 0 = from the
                                   // budget, and then no more than threads + 1
  std::size_t member_cache = 0;    // members kept resident; 0 = from the budget
  double memory_budget_mb = 2048;  // bound for the products and pairs in flight
  bool resume = false;
  std::size_t tile = 8;            // pairs are issued in tiles of tile × tile members
  bool save_pairs = false;         // also write DIR/pairs/<s>_<t>/{result.json,mapped.ply}
  bool progress = true;            // progress on stderr
  std::string trace_file;          // Chrome trace-event JSON of the run (graph/trace.hpp); "" = none
  // When set, replaces the potential as the compared attribute (a custom per-member field).
  std::function<std::shared_ptr<const ScalarAttribute>(const Structure&)> attribute;

  // Distribution hooks (shards, MPI). owns: which planned pairs this process computes (all
  // when unset). task_source: when set, the pairs come from it instead of the plan, one per
  // call, until it returns false (dynamic assignment); the journal still skips finished ones.
  std::function<bool(const PairTask&)> owns;
  std::function<bool(PairTask&)> task_source;
  std::string journal_file = "journal.jsonl";  // relative to the output directory; "" = none
  bool write_outputs = true;                     // matrices and summary.json at the end
};

// The pairs an ensemble compares, in tile order (members reused while they are cached).
std::vector<PairTask> plan_pairs(std::size_t members, const EnsembleOptions& o);
// The same pairs in the order a process issues them: blocks of `sources` source members ×
// `tile` targets, so that a block's sources stay in a cache of about sources + tile members
// while every target passes once per block. (Plan order, which numbers the pairs for shards,
// brings each target back once per `tile` sources.)
std::vector<PairTask> issue_order(std::vector<PairTask> pairs, std::size_t sources, std::size_t tile);

struct EnsembleSummary {
  std::size_t planned = 0, resumed = 0, computed = 0, failed = 0;
  bool interrupted = false;
  double wall_s = 0, pairs_per_s = 0;
  double peak_rss_mb = 0;
  std::size_t peak_in_flight = 0, max_in_flight = 0, member_cache = 0;
  std::vector<std::size_t> member_computations;  // per member
  int threads = 0;
  std::vector<std::size_t> device_pairs;  // per device: the pairs this run computed there
  std::vector<double> device_busy;        // with a trace: per device, the fraction of the wall time busy
  std::vector<bool> device_retired;       // per device: retired after failing pairs (DeviceHealth)
};

// How o.memory_budget_mb is shared, with the members' largest estimates: the member cache
// (o.member_cache, or as many members as half of the budget beyond the program's holds, at
// least 2), then the pairs in flight (o.max_in_flight, or as many as the rest holds, at least 1
// and at most threads + 1).
struct MemoryPlan {
  std::size_t in_flight = 1, cache = 2;
};
MemoryPlan plan_memory(const std::vector<Structure>& members, const EnsembleOptions& o, std::size_t threads);

// Nodes: pairs (input) → limiter (max_in_flight pairs) → admit → the member stages
// (member_cache ⇄ member_products) → self_pairs (a member against itself goes straight to
// record) → the pair stages (align → lattice → [a free device slot] gvf → map → refine [the
// slot back] → measure) → record → journal (serial) → finished (broadcast) → release →
// limiter.decrement.
// member_cache and journal are serial; every other node takes any number of messages at once
// (unlimited function, multifunction and async nodes). What runs at once is bounded by three
// things: the limiter (at most max_in_flight pairs between it and release); the device slots
// (2 per device: a pair holds one from gvf to the end of refine); and the threads that run the
// node bodies, which run() caps with a process-wide tbb::global_control at threads + 1 (the
// `threads` TBB workers and the thread waiting in run()). The GVF's completions are handed on by
// the pair stages' own completion thread, outside that cap.
// Attach your own nodes to finished(); dot() draws the graph with each stage's place.
class EnsembleGraph {
public:
  EnsembleGraph(std::vector<Structure> members, EnsembleOptions o, std::string out_dir,
                std::shared_ptr<ocl::Context> ctx);
  // On several devices (each context its own device): pairs are placed by readiness, the
  // member stage runs on the first; summary.json and the journal say where each pair ran.
  EnsembleGraph(std::vector<Structure> members, EnsembleOptions o, std::string out_dir,
                std::vector<std::shared_ptr<ocl::Context>> devices);
  ~EnsembleGraph();

  tbb::flow::graph& graph() { return graph_; }
  tbb::flow::broadcast_node<PairRecord>& finished() { return finished_; }
  const std::vector<Structure>& members() const { return members_; }
  MemberCache& member_cache() { return cache_; }
  // The graph as Graphviz DOT.
  std::string dot() const;

  // Runs every planned pair this process owns (EnsembleOptions::owns) that is not already in the
  // journal, or the pairs of task_source; writes the matrices and summary.json when write_outputs.
  EnsembleSummary run(Interrupter* interrupter = nullptr);
  // The records of the last run: the journal's earlier ones, then this run's.
  const std::vector<PairRecord>& records() const { return all_records_; }
  // The journal's header for these members and options (what resume and merge compare).
  nlohmann::json journal_header() const;

private:
  void connect();                                                     // the edges
  MemberRecipe member_recipe();  // the member cache's
  PairTask next_pair(tbb::flow_control& fc);                          // pairs (input node)
  PairFlow admit(const PairTask& t);
  void warm_devices();
  PairRecord record(const PairFlow& p);
  PairRecord to_journal(const PairRecord& r);                         // journal (serial)
  void run_graph(EnsembleSummary& sum);
  void count_run(EnsembleSummary& sum, std::chrono::steady_clock::time_point t0);
  void write_outputs(const EnsembleSummary& sum) const;
  void report_pdb2pqr(std::size_t member, const MemberProducts& m);  // stderr line, journal member line

  std::vector<Structure> members_;
  EnsembleOptions options_;
  std::string dir_;
  std::vector<std::unique_ptr<ContextPool>> pools_;  // one per device
  ContextPool& pool_;                                // the first: member stage, pair outputs
  std::size_t threads_ = 0;
  MemoryPlan memory_;  // plan_memory's, made once: the cache's size and max_in_flight_
  MemberCache cache_;
  std::unique_ptr<Journal> journal_;
  PairPlan plan_;         // planned → owned → done → pending, made by run()
  std::vector<PairTask> issue_;  // plan_.pending() in the order the input node issues it (issue_order)
  std::size_t next_ = 0;        // the next of issue_
  Interrupter* interrupter_ = nullptr;
  std::atomic<std::size_t> in_flight_{0}, peak_in_flight_{0};
  std::vector<PairRecord> records_, all_records_;
  std::size_t max_in_flight_ = 0;

  tbb::flow::graph graph_;
  tbb::flow::input_node<PairTask> pairs_;
  tbb::flow::limiter_node<PairTask> limiter_;
  tbb::flow::function_node<PairTask, PairFlow> admit_;
  MemberStageNodes member_stages_;
  // A member against itself skips the pair stages (self_pair_record): port 0 → pair stages,
  // port 1 → record.
  using SelfPairs = tbb::flow::multifunction_node<PairFlow, std::tuple<PairFlow, PairFlow>>;
  SelfPairs self_pairs_;
  PairStageNodes pair_stages_;
  tbb::flow::function_node<PairFlow, PairRecord> record_;
  tbb::flow::function_node<PairRecord, PairRecord> journal_node_;
  tbb::flow::broadcast_node<PairRecord> finished_;
  tbb::flow::function_node<PairRecord, tbb::flow::continue_msg> release_;
  std::function<void(std::size_t, std::size_t)> on_progress_;
};

// Rough bytes a member's products and a pair in flight take (for the budget).
double estimate_member_mb(const Structure& s, const DensityOptions& o);
double estimate_pair_mb(const Structure& s, const DensityOptions& o);
// Peak resident set of this process so far (VmHWM), MB.
double peak_rss_mb();

}  // namespace surfdiff
