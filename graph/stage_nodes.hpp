// The member and pair stages as oneTBB flow-graph nodes, for the ensemble graph and for
// programs that wire them into graphs of their own. Neither class waits for its graph or holds
// a singleton: they add nodes to the graph they are given, and the caller runs it.
//
//   MemberStageNodes: PairFlow (task only) → member_cache (serial; owns the member products:
//     asks member_products for a member nobody has computed yet and keeps the pair waiting,
//     without a thread, until both members are there) → PairFlow (source, target set).
//     member_products (unlimited, device): structure → density → surface → potential, one
//     member per message (prepare_member).
//   PairStageNodes: PairFlow → align → lattice → gvf → map → refine → measure → PairFlow
//     (result set; the intermediate products released). gvf is an async_node: its body
//     enqueues the GVF, flushes and returns; the event's callback hands the pair to the
//     completion thread, which puts it on through the node's gateway (reserve_wait before,
//     release_wait after), so no worker waits for the device. With --gvf-tolerance > 0 (an
//     early stop decided on the host) gvf runs synchronously instead. map and refine still wait
//     for their kernels (their step counts depend on values read back); blocking_waits() shows it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <tbb/flow_graph.h>

#include "graph/completion_thread.hpp"
#include "graph/context_pool.hpp"
#include "graph/member_cache.hpp"
#include "graph/stage_messages.hpp"

namespace surfdiff {

// What --dot and the documentation say about a stage.
struct StageInfo {
  std::string name, does;
  StagePlace place;
};

class MemberStageNodes {
public:
  MemberStageNodes(tbb::flow::graph& g, MemberCache& cache, ContextPool& pool);
  tbb::flow::receiver<PairFlow>& input();
  tbb::flow::sender<PairFlow>& output();
  static const std::vector<StageInfo>& stages();  // member_cache, member_products

private:
  using Indexed = tbb::flow::indexer_node<PairFlow, MemberMessage>;
  using CacheNode = tbb::flow::multifunction_node<Indexed::output_type, std::tuple<MemberRequest, PairFlow>>;
  void on_input(const Indexed::output_type& in, CacheNode::output_ports_type& ports);
  void resolve(PairFlow p, CacheNode::output_ports_type& ports);
  MemberMessage compute(const MemberRequest& r);

  MemberCache& cache_;
  ContextPool& pool_;
  std::vector<std::vector<PairFlow>> waiting_;  // per member: pairs waiting for it (cache node only)
  Indexed indexer_;
  CacheNode cache_node_;
  tbb::flow::function_node<MemberRequest, MemberMessage> products_;
};

class PairStageNodes {
public:
  // include_member_times: add the members' t_vol and t_mesh to each pair's (a cold pair).
  PairStageNodes(tbb::flow::graph& g, const PairOptions& o, ContextPool& pool,
                 bool include_member_times = false);
  tbb::flow::receiver<PairFlow>& input();
  tbb::flow::sender<PairFlow>& output();
  static const std::vector<StageInfo>& stages();  // align … measure, in order
  // Test hook: the blocking OpenCL calls (reads, writes, clFinish) a stage's bodies made on
  // the graph's workers so far (the completion thread's are not counted).
  std::size_t blocking_waits(const std::string& stage) const;

private:
  using Node = tbb::flow::function_node<PairFlow, PairFlow>;
  using AsyncNode = tbb::flow::async_node<PairFlow, PairFlow>;
  void gvf_body(const PairFlow& in, AsyncNode::gateway_type& gateway);

  std::shared_ptr<const PairOptions> options_;
  ContextPool& pool_;
  std::vector<std::unique_ptr<std::atomic<std::size_t>>> waits_;  // per stage
  std::vector<std::unique_ptr<Node>> nodes_;                      // the function_node stages
  std::unique_ptr<AsyncNode> gvf_;
  CompletionThread completion_;  // last: joined before the nodes go
};

}  // namespace surfdiff
