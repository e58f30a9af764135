#include "graph/stage_nodes.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <stdexcept>

#include "opencl/blocking_waits.hpp"
#include "opencl/error.hpp"
#include "opencl/gvf.hpp"

namespace surfdiff {

std::string error_text(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return x.what();
  } catch (...) {
    return "unknown error";
  }
}

std::string pair_name(const PairFlow& p) {
  std::string s = std::to_string(p.task.source) + "_" + std::to_string(p.task.target);
  if (p.source && p.target) s += " " + p.source->structure.label + " -> " + p.target->structure.label;
  return s;
}

// ---- member stages ----

MemberStageNodes::MemberStageNodes(tbb::flow::graph& g, MemberCache& cache, ContextPool& pool)
    : cache_(cache),
      pool_(pool),
      waiting_(cache.size()),
      indexer_(g),
      cache_node_(g, tbb::flow::serial,
                  [this](const Indexed::output_type& in, CacheNode::output_ports_type& ports) { on_input(in, ports); }),
      products_(g, tbb::flow::unlimited, [this](const MemberRequest& r) { return compute(r); }) {
  tbb::flow::make_edge(indexer_, cache_node_);
  tbb::flow::make_edge(tbb::flow::output_port<0>(cache_node_), products_);
  tbb::flow::make_edge(products_, tbb::flow::input_port<1>(indexer_));
}

tbb::flow::receiver<PairFlow>& MemberStageNodes::input() { return tbb::flow::input_port<0>(indexer_); }
tbb::flow::sender<PairFlow>& MemberStageNodes::output() { return tbb::flow::output_port<1>(cache_node_); }

const std::vector<StageInfo>& MemberStageNodes::stages() {
  static const std::vector<StageInfo> s = {
      {"member_cache", "owns the member products; a pair waits here for its two members", StagePlace::Host},
      {"member_products", "structure, density, surface (marching tetrahedra + regularisation), potential",
       StagePlace::Device},
  };
  return s;
}

void MemberStageNodes::on_input(const Indexed::output_type& in, CacheNode::output_ports_type& ports) {
  if (in.tag() == 0) {
    resolve(tbb::flow::cast_to<PairFlow>(in), ports);
    return;
  }
  const MemberMessage& m = tbb::flow::cast_to<MemberMessage>(in);
  cache_.store(m.member, m.products, m.error);
  std::vector<PairFlow> woken;
  woken.swap(waiting_[m.member]);
  for (PairFlow& p : woken) resolve(std::move(p), ports);
}

// Fills the pair's members from the cache, source first; a pair whose member is not there yet
// waits in that member's list (asking for it when nobody computes it).
void MemberStageNodes::resolve(PairFlow p, CacheNode::output_ports_type& ports) {
  for (const bool source : {true, false}) {
    std::shared_ptr<const MemberProducts>& slot = source ? p.source : p.target;
    const std::size_t i = source ? p.task.source : p.task.target;
    if (slot) continue;
    std::exception_ptr error;
    switch (cache_.claim(i, slot, error)) {
      case MemberCache::State::Ready: continue;
      case MemberCache::State::Failed:
        p.error = error_text(error);
        std::get<1>(ports).try_put(p);
        return;
      case MemberCache::State::Claimed:
        std::get<0>(ports).try_put(MemberRequest{i});
        [[fallthrough]];
      case MemberCache::State::Computing: waiting_[i].push_back(std::move(p)); return;
    }
  }
  std::get<1>(ports).try_put(p);
}

MemberMessage MemberStageNodes::compute(const MemberRequest& r) {
  MemberMessage m;
  m.member = r.member;
  const double t0 = trace_ ? trace_->now_us() : 0;
  struct Span {  // recorded however compute() ends
    Trace* trace;
    double t0;
    std::string pair;
    ~Span() {
      if (trace) trace->host_span("member_products", pair, t0, trace->now_us());
    }
  } span{trace_, t0, "member " + std::to_string(r.member)};
  try {
    ContextPool::Lease lease = pool_.acquire();
    m.products = std::make_shared<const MemberProducts>(cache_.compute(r.member, lease.get()));
  } catch (...) {
    m.error = std::current_exception();
  }
  return m;
}

// ---- pair stages ----

const std::vector<StageInfo>& PairStageNodes::stages() {
  static const std::vector<StageInfo> s = {
      {"align", "rigid superposition of S onto T", StagePlace::Host},
      {"lattice", "pair lattice, both densities and active cells on it", StagePlace::Host},
      {"gvf", "border forces, two-way GVF (Eq. 5)", StagePlace::Device},
      {"map", "mapping deformation of S's vertices onto T", StagePlace::Device},
      {"refine", "refinement and transport onto T, backtracking onto S", StagePlace::Device},
      {"measure", "unmapped triangles, attributes, descriptors", StagePlace::Host},
  };
  return s;
}

namespace {

double now_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

// Counts this thread's blocking OpenCL calls into a stage's counter while it lives.
struct CountBlockingWaits {
  explicit CountBlockingWaits(std::atomic<std::size_t>& c) { ocl::count_blocking_waits_into(&c); }
  ~CountBlockingWaits() { ocl::count_blocking_waits_into(nullptr); }
};

using Step = std::function<void(PairFlow&, const ocl::Context*)>;

// A stage's body: passes failed pairs on untouched, turns an exception into the pair's error,
// and leases a device queue for the stages that run kernels.
// A span of one stage for one pair, on the host worker's track (and the device's, for a
// device stage), recorded when it goes out of scope.
struct StageSpan {
  Trace* trace;
  const char* name;
  const PairFlow& p;
  const std::vector<ContextPool*>& devices;
  bool on_device;
  std::string pair = trace ? pair_name(p) : std::string();
  double t0 = trace ? trace->now_us() : 0;
  ~StageSpan() {
    if (!trace) return;
    const double t1 = trace->now_us();
    trace->host_span(name, pair, t0, t1);
    const int d = std::max(0, p.device);
    if (on_device) trace->device_span(d, devices.at(std::size_t(d))->base().device().name, name, pair, t0, t1);
  }
};

auto stage_body(Step step, StagePlace place, const std::vector<ContextPool*>& devices,
                std::atomic<std::size_t>& waits, Trace* const& trace, const char* name) {
  return [step = std::move(step), place, &devices, &waits, &trace, name](PairFlow p) {
    if (!p.ok()) return p;
    const CountBlockingWaits counting(waits);
    const StageSpan span{trace, name, p, devices, place == StagePlace::Device};
    try {
      if (place == StagePlace::Device) {
        ContextPool::Lease lease = devices.at(std::size_t(std::max(0, p.device)))->acquire();
        step(p, lease.get());
      } else {
        step(p, nullptr);
      }
    } catch (...) {
      p.error = error_text(std::current_exception());
    }
    return p;
  };
}

// The function_node stages, in order (gvf, the async_node, between lattice and map).
std::vector<Step> pair_steps(std::shared_ptr<const PairOptions> o, bool member_times) {
  return {
      [o](PairFlow& p, const ocl::Context*) {
        p.alignment = std::make_shared<const PairAlignment>(align_stage(*p.source, *p.target, *o));
      },
      [o](PairFlow& p, const ocl::Context*) {
        p.geometry = std::make_shared<const PairGeometry>(lattice_stage(*p.source, *p.target, *p.alignment, *o));
      },
      [o](PairFlow& p, const ocl::Context* c) {
        p.mapping = std::make_shared<const PairMapping>(map_stage(*p.source, *p.alignment, *p.geometry, *p.field, *o, c));
      },
      [o](PairFlow& p, const ocl::Context* c) {
        p.mapping = std::make_shared<const PairMapping>(refine_stage(*p.mapping, *p.geometry, *p.field, *o, c));
      },
      [o, member_times](PairFlow& p, const ocl::Context*) {
        p.result = std::make_shared<const PairResult>(
            measure_stage(*p.source, *p.target, *p.alignment, *p.geometry, *p.field, *p.mapping, *o, member_times));
        p.alignment.reset(), p.geometry.reset(), p.field.reset(), p.mapping.reset();
        p.source.reset(), p.target.reset();
      },
  };
}

constexpr std::size_t kGvf = 2;  // the gvf stage's place in stages()

}  // namespace

PairStageNodes::PairStageNodes(tbb::flow::graph& g, const PairOptions& o, ContextPool& pool,
                               bool include_member_times)
    : PairStageNodes(g, o, std::vector<ContextPool*>{&pool}, include_member_times) {}

PairStageNodes::PairStageNodes(tbb::flow::graph& g, const PairOptions& o, std::vector<ContextPool*> devices,
                               bool include_member_times, std::size_t slots_per_device)
    : graph_(g), options_(std::make_shared<const PairOptions>(o)), devices_(std::move(devices)) {
  if (devices_.empty()) throw std::invalid_argument("PairStageNodes: no device");
  for (std::size_t k = 0; k < stages().size(); ++k) waits_.push_back(std::make_unique<std::atomic<std::size_t>>(0));
  const std::vector<Step> steps = pair_steps(options_, include_member_times);
  for (std::size_t k = 0, step = 0; k < stages().size(); ++k) {
    if (k == kGvf) continue;
    nodes_.push_back(std::make_unique<Node>(g, tbb::flow::unlimited,
                                            stage_body(steps[step++], stages()[k].place, devices_, *waits_[k],
                                                       trace_, stages()[k].name.c_str())));
  }
  gvf_ = std::make_unique<AsyncNode>(g, tbb::flow::unlimited,
                                     [this](const PairFlow& in, AsyncNode::gateway_type& gw) { gvf_body(in, gw); });
  place_devices(g, slots_per_device);
  tbb::flow::make_edge(*nodes_[0], *nodes_[1]);                       // align → lattice
  tbb::flow::make_edge(*nodes_[1], *waiting_);                        // lattice → waiting for a device
  tbb::flow::make_edge(*place_, *gvf_);                               // placed → gvf
  tbb::flow::make_edge(*gvf_, *nodes_[2]);                            // gvf → map
  tbb::flow::make_edge(*nodes_[2], *nodes_[3]);                       // map → refine
  tbb::flow::make_edge(*nodes_[3], *release_);                        // refine → the slot back
  tbb::flow::make_edge(tbb::flow::output_port<0>(*release_), *nodes_[4]);  // → measure
}

// waiting + free_slots → join (reserving: a pair leaves the queue only with a slot) → place;
// release gives the slot back after the pair's last device stage.
void PairStageNodes::place_devices(tbb::flow::graph& g, std::size_t slots_per_device) {
  waiting_ = std::make_unique<tbb::flow::queue_node<PairFlow>>(g);
  free_slots_ = std::make_unique<tbb::flow::queue_node<int>>(g);
  join_ = std::make_unique<tbb::flow::join_node<Placed, tbb::flow::reserving>>(g);
  place_ = std::make_unique<tbb::flow::function_node<Placed, PairFlow>>(g, tbb::flow::unlimited, [](const Placed& in) {
    PairFlow p = std::get<0>(in);
    p.device = std::get<1>(in);
    return p;
  });
  release_ = std::make_unique<Release>(g, tbb::flow::unlimited, [](const PairFlow& p, Release::output_ports_type& out) {
    std::get<1>(out).try_put(p.device);
    std::get<0>(out).try_put(p);
  });
  tbb::flow::make_edge(*waiting_, tbb::flow::input_port<0>(*join_));
  tbb::flow::make_edge(*free_slots_, tbb::flow::input_port<1>(*join_));
  tbb::flow::make_edge(*join_, *place_);
  tbb::flow::make_edge(tbb::flow::output_port<1>(*release_), *free_slots_);
  for (std::size_t s = 0; s < std::max<std::size_t>(1, slots_per_device); ++s)
    for (std::size_t d = 0; d < devices_.size(); ++d) free_slots_->try_put(int(d));
}

PairStageNodes::~PairStageNodes() { graph_.wait_for_all(); }

tbb::flow::receiver<PairFlow>& PairStageNodes::input() { return *nodes_.front(); }
tbb::flow::sender<PairFlow>& PairStageNodes::output() { return *nodes_.back(); }

std::size_t PairStageNodes::blocking_waits(const std::string& stage) const {
  for (std::size_t k = 0; k < stages().size(); ++k)
    if (stages()[k].name == stage) return waits_[k]->load();
  throw std::invalid_argument("no pair stage '" + stage + "'");
}

// Enqueues the pair's GVF and returns; finish_gvf puts the pair on from the completion thread.
void PairStageNodes::gvf_body(const PairFlow& in, AsyncNode::gateway_type& gateway) {
  if (!in.ok()) {
    gateway.try_put(in);
    return;
  }
  const CountBlockingWaits counting(*waits_[kGvf]);
  PairFlow p = in;
  if (options_->gvf.tolerance > 0.0f) {  // an early stop reads residuals on the host: synchronous
    gateway.try_put(stage_body([this](PairFlow& q, const ocl::Context* c) {
                      q.field = std::make_shared<const PairField>(gvf_stage(*q.geometry, *options_, c));
                    }, StagePlace::Device, devices_, *waits_[kGvf], trace_, "gvf")(p));
    return;
  }
  const StageSpan enqueue_span{trace_, "gvf enqueue", p, devices_, false};
  try {
    const double t0 = now_ms();
    const double t0_us = trace_ ? trace_->now_us() : 0;
    ContextPool& pool = *devices_.at(std::size_t(std::max(0, p.device)));
    std::shared_ptr<ContextPool::Lease> lease(new ContextPool::Lease(pool.acquire()));
    const PairGeometry& g = *p.geometry;
    std::shared_ptr<GvfPending> pending = enqueue_two_way_gvf(g.density_S, g.active_S, g.density_T, g.active_T,
                                                              options_->gvf, *lease->get());
    gateway.reserve_wait();
    try {
      cl_event done = pending->commands->done;
      completion_.when_complete(done, [this, p, pending, lease, t0, t0_us, &gateway](cl_int status) mutable {
        PairFlow q = std::move(p);
        if (trace_)
          trace_->device_span(std::max(0, q.device), lease->get()->device().name, "gvf", pair_name(q), t0_us,
                              trace_->now_us());
        if (status == CL_COMPLETE)
          q.field = std::make_shared<const PairField>(PairField{finish_two_way_gvf(*pending), now_ms() - t0});
        else
          q.error = "the GVF on " + lease->get()->device().name + " failed: " + ocl::error_name(status);
        pending.reset();  // the event and buffers, then the queue, go back before the pair goes on
        lease.reset();
        gateway.try_put(q);
        gateway.release_wait();
      });
    } catch (...) {
      gateway.release_wait();
      throw;
    }
  } catch (...) {
    p.error = error_text(std::current_exception());
    gateway.try_put(p);
  }
}

}  // namespace surfdiff
