// The member and pair stages as oneTBB flow-graph nodes, for the ensemble graph and for
// programs that wire them into graphs of their own. Neither class waits for its graph or holds
// a singleton: they add nodes to the graph they are given, and the caller runs it.
//
//   MemberStageNodes: PairFlow (task only) → member_cache (serial; owns the member products:
//     asks member_products for a member nobody has computed yet and keeps the pair waiting,
//     without a thread, until both members are there) → PairFlow (source, target set).
//     The member chain (graph/member_chain.hpp), one member per message, every node unlimited:
//     member_input (host: potential, atoms, lattice) → member_density (device) →
//     member_surface (host: marching tetrahedra) → member_regularise (device: the iterations,
//     five at a time, the frozen count read back without blocking) → member_finish (host) →
//     member_cache. The device stages are async_nodes completed by the completion thread.
//   PairStageNodes: PairFlow → align → lattice → (a free device slot) → gvf → map → refine →
//     measure → PairFlow (result set; the intermediate products released). gvf, map and the
//     refine walks are async_nodes: a body enqueues its commands, flushes and returns; the
//     event's callback hands the pair to the completion thread, which enqueues the walk's next
//     launch when vertices still move (the frozen count read back without blocking) or puts the
//     pair on through the node's gateway (reserve_wait before, release_wait after), so no
//     worker waits for the device. refine is a loop in the graph: refine_split (host: split the
//     long edges, append the last level's walks) ⇄ refine_walks (device: midpoints onto T, then
//     back onto S). With --gvf-tolerance > 0 (an early stop decided on the host) gvf runs
//     synchronously. blocking_waits() counts what the workers wait for: 0 in every pair stage.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <tbb/flow_graph.h>

#include "graph/completion_thread.hpp"
#include "graph/context_pool.hpp"
#include "graph/member_cache.hpp"
#include "graph/stage_messages.hpp"
#include "graph/trace.hpp"

namespace surfdiff {

// What --dot and the documentation say about a stage.
// "3_5 1ard -> 1znf": the pair's member indices and labels (for traces).
std::string pair_name(const PairFlow& p);

struct StageInfo {
  std::string name, does;
  StagePlace place;
};

class MemberStageNodes {
public:
  MemberStageNodes(tbb::flow::graph& g, MemberCache& cache, ContextPool& pool);
  ~MemberStageNodes();  // lets g finish what its device stages started
  tbb::flow::receiver<PairFlow>& input();
  tbb::flow::sender<PairFlow>& output();
  // member_cache, then the member chain in order: member_input … member_finish.
  static const std::vector<StageInfo>& stages();
  void set_trace(Trace* trace) { trace_ = trace; }  // nullptr: no trace (before the graph runs)
  // Test hook, as PairStageNodes::blocking_waits: 0 in every member stage.
  std::size_t blocking_waits(const std::string& stage) const;

private:
  using Indexed = tbb::flow::indexer_node<PairFlow, MemberMessage>;
  using CacheNode = tbb::flow::multifunction_node<Indexed::output_type, std::tuple<MemberRequest, PairFlow>>;
  using Step = tbb::flow::function_node<MemberFlow, MemberFlow>;
  using DeviceStep = tbb::flow::async_node<MemberFlow, MemberFlow>;
  void on_input(const Indexed::output_type& in, CacheNode::output_ports_type& ports);
  void resolve(PairFlow p, CacheNode::output_ports_type& ports);
  MemberFlow input_body(const MemberRequest& r);
  MemberFlow surface_body(MemberFlow f);
  MemberMessage finish_body(const MemberFlow& f);
  void density_body(const MemberFlow& in, DeviceStep::gateway_type& gateway);
  void regularise_body(const MemberFlow& in, DeviceStep::gateway_type& gateway);
  // Leases a queue of the pool's device, calls start(flow, queue, done) and puts the member
  // on through the gateway once done(flow) is called from the completion thread
  // (reserve_wait/release_wait around it); an exception becomes the member's error.
  using Done = std::function<void(MemberFlow)>;
  using Start = std::function<void(MemberFlow&, const ocl::Context&, Done)>;
  void run_async(const MemberFlow& in, DeviceStep::gateway_type& gateway, std::size_t stage, const Start& start);

  tbb::flow::graph& graph_;
  MemberCache& cache_;
  ContextPool& pool_;
  Trace* trace_ = nullptr;
  std::vector<std::unique_ptr<std::atomic<std::size_t>>> waits_;  // per stage
  std::vector<std::vector<PairFlow>> waiting_;  // per member: pairs waiting for it (cache node only)
  Indexed indexer_;
  CacheNode cache_node_;
  tbb::flow::function_node<MemberRequest, MemberFlow> input_;
  DeviceStep density_;
  Step surface_;
  DeviceStep regularise_;
  tbb::flow::function_node<MemberFlow, MemberMessage> finish_;
  CompletionThread completion_;  // last: joined before the nodes go
};

// A device's record in placement. A pair that fails in a device stage is moved to a device it
// has not failed on, while one is left (its record then names what failed: device_errors);
// a device that fails two pairs in a row is retired (given no more pairs) while another
// device is in service, so the run completes on the others.
struct DeviceHealth {
  std::size_t failures = 0, in_a_row = 0;
  bool retired = false;
  std::string last_error;
};

class PairStageNodes {
public:
  // include_member_times: add the members' t_vol and t_mesh to each pair's (a cold pair).
  PairStageNodes(tbb::flow::graph& g, const PairOptions& o, ContextPool& pool,
                 bool include_member_times = false);
  // On several devices (one pool each): a pair takes a device when it has a free slot, of
  // slots_per_device each (placement by readiness: a faster device frees its slots sooner and
  // takes more pairs); its gvf, map and refine stages run there, and PairFlow::device says which.
  PairStageNodes(tbb::flow::graph& g, const PairOptions& o, std::vector<ContextPool*> devices,
                 bool include_member_times = false, std::size_t slots_per_device = 2);
  // The free device slots are put into the graph when constructed (tasks of g): the destructor
  // lets g run them before the nodes go, so a graph that never ran can be destroyed safely.
  ~PairStageNodes();
  tbb::flow::receiver<PairFlow>& input();
  tbb::flow::sender<PairFlow>& output();
  static const std::vector<StageInfo>& stages();  // align … measure, in order
  // Test hook: the blocking OpenCL calls (reads, writes, clFinish) a stage's bodies made on
  // the graph's workers so far (the completion thread's are not counted).
  std::size_t blocking_waits(const std::string& stage) const;
  // What placement knows of device d: the pairs that failed there, and whether it was retired.
  DeviceHealth device_health(std::size_t d) const;
  // Records a span per stage and pair into trace (nullptr: none); set before the graph runs.
  void set_trace(Trace* trace) { trace_ = trace; }

private:
  using Node = tbb::flow::function_node<PairFlow, PairFlow>;
  using AsyncNode = tbb::flow::async_node<PairFlow, PairFlow>;
  using Placed = std::tuple<PairFlow, int>;
  using Place = tbb::flow::multifunction_node<Placed, std::tuple<PairFlow, PairFlow>>;  // gvf, waiting
  using Release = tbb::flow::multifunction_node<PairFlow, std::tuple<PairFlow, int, PairFlow>>;  // on, slot, retry
  void place(const Placed& in, Place::output_ports_type& out);
  void release(const PairFlow& in, Release::output_ports_type& out);
  using RefineSplit = tbb::flow::multifunction_node<PairFlow, std::tuple<PairFlow, PairFlow>>;
  void gvf_body(const PairFlow& in, AsyncNode::gateway_type& gateway);
  void map_body(const PairFlow& in, AsyncNode::gateway_type& gateway);
  void refine_split_body(const PairFlow& in, RefineSplit::output_ports_type& ports);
  void refine_walks_body(const PairFlow& in, AsyncNode::gateway_type& gateway);
  // Runs f(p, device queue) on a leased queue of p's device, puts the pair on through the
  // gateway when what it started completes (reserve_wait/release_wait around it), and turns an
  // exception into the pair's error.
  using Start = std::function<void(PairFlow& p, std::shared_ptr<ContextPool::Lease> lease,
                                   std::function<void(PairFlow)> finish)>;
  void run_async(const PairFlow& in, AsyncNode::gateway_type& gateway, std::size_t stage, const Start& start);
  void place_devices(tbb::flow::graph& g, std::size_t slots_per_device);

  tbb::flow::graph& graph_;
  std::shared_ptr<const PairOptions> options_;
  std::vector<ContextPool*> devices_;
  Trace* trace_ = nullptr;
  std::vector<std::unique_ptr<std::atomic<std::size_t>>> waits_;  // per stage
  std::vector<std::unique_ptr<Node>> nodes_;                      // the function_node stages
  std::unique_ptr<AsyncNode> gvf_, map_, refine_walks_;
  std::unique_ptr<RefineSplit> refine_split_;
  std::unique_ptr<tbb::flow::queue_node<PairFlow>> waiting_;   // pairs waiting for a device
  std::unique_ptr<tbb::flow::queue_node<int>> free_slots_;     // one token per free device slot
  std::unique_ptr<tbb::flow::join_node<Placed, tbb::flow::reserving>> join_;
  std::unique_ptr<Place> place_;
  mutable std::mutex health_mutex_;
  std::vector<DeviceHealth> health_;  // per device
  std::unique_ptr<Release> release_;                           // after refine: the slot back
  CompletionThread completion_;  // last: joined before the nodes go
};

}  // namespace surfdiff
