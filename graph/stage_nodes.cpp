#include "graph/stage_nodes.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>

#include "graph/clock.hpp"
#include "graph/device_stage.hpp"
#include "opencl/blocking_waits.hpp"
#include "opencl/error.hpp"
#include "opencl/gvf.hpp"
#include "opencl/mapping.hpp"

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
    const detail::CountBlockingWaits counting(waits);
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

// The function_node stages: align, lattice, measure (gvf, map and refine are asynchronous).
std::vector<Step> pair_steps(std::shared_ptr<const PairOptions> o, bool member_times) {
  return {
      [o](PairFlow& p, const ocl::Context*) {
        p.alignment = std::make_shared<const PairAlignment>(align_stage(*p.source, *p.target, *o));
      },
      [o](PairFlow& p, const ocl::Context*) {
        p.geometry = std::make_shared<const PairGeometry>(lattice_stage(*p.source, *p.target, *p.alignment, *o));
      },
      [o, member_times](PairFlow& p, const ocl::Context*) {
        p.result = std::make_shared<const PairResult>(
            measure_stage(*p.source, *p.target, *p.alignment, *p.geometry, *p.field, *p.mapping, *o, member_times));
        p.alignment.reset(), p.geometry.reset(), p.field.reset(), p.mapping.reset();
        p.source.reset(), p.target.reset();
      },
  };
}

// The pair's two walkways on ctx: the GVF's own, which it packed from g's densities, when it ran
// on ctx's OpenCL context; else made here from the field.
PairWalkways pair_walkways(const ocl::Context& ctx, const GvfField& field, const PairGeometry& g) {
  if (field.walkway_target && field.walkway_source && ctx.shares(*field.walkway_target))
    return {field.walkway_target, field.walkway_source};
  return {std::make_shared<const ocl::Buffer>(device_walkway(ctx, field, g.density_T)),
          std::make_shared<const ocl::Buffer>(device_walkway(ctx, field, g.density_S))};
}

// Starts the walk of start on reach's walkway; then(paths) runs on the completion thread.
void start_walk(CompletionThread& completion, const ocl::Context& ctx, const ocl::Buffer& walkway,
                std::shared_ptr<const std::vector<Vec3>> start, const PairField& f, const ScalarField& reach,
                const MappingOptions& mo, std::function<void(VertexPaths)> then, std::function<void(std::exception_ptr)> fail) {
  const DeviceWalk w = device_walk(*start, f.gvf, reach, mo);
  auto walk = std::make_shared<ocl::MapWalk>(ctx, w.grid, walkway, w.xyz, w.schedule);
  const cl_event first = walk->start();
  detail::drive_walk(completion, walk, first, [walk, start, then, fail](std::exception_ptr error) {
    if (error) return fail(error);
    try {
      then(paths_from_run(*start, walk->take()));
    } catch (...) {
      fail(std::current_exception());
    }
  }, "the mapping walk on " + ctx.device().name);
}

constexpr std::size_t kAlign = 0, kLattice = 1, kGvf = 2, kMap = 3, kRefine = 4, kMeasure = 5;  // in stages()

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
  for (const std::size_t k : {kAlign, kLattice, kMeasure})
    nodes_.push_back(std::make_unique<Node>(g, tbb::flow::unlimited,
                                            stage_body(steps[nodes_.size()], stages()[k].place, devices_, *waits_[k],
                                                       trace_, stages()[k].name.c_str())));
  gvf_ = std::make_unique<AsyncNode>(g, tbb::flow::unlimited,
                                     [this](const PairFlow& in, AsyncNode::gateway_type& gw) { gvf_body(in, gw); });
  map_ = std::make_unique<AsyncNode>(g, tbb::flow::unlimited,
                                     [this](const PairFlow& in, AsyncNode::gateway_type& gw) { map_body(in, gw); });
  refine_split_ = std::make_unique<RefineSplit>(
      g, tbb::flow::unlimited,
      [this](const PairFlow& in, RefineSplit::output_ports_type& ports) { refine_split_body(in, ports); });
  refine_walks_ = std::make_unique<AsyncNode>(
      g, tbb::flow::unlimited, [this](const PairFlow& in, AsyncNode::gateway_type& gw) { refine_walks_body(in, gw); });
  place_devices(g, slots_per_device);
  tbb::flow::make_edge(*nodes_[0], *nodes_[1]);                                // align → lattice
  tbb::flow::make_edge(*nodes_[1], *waiting_);                                 // lattice → waiting for a device
  tbb::flow::make_edge(tbb::flow::output_port<0>(*place_), *gvf_);            // placed → gvf
  tbb::flow::make_edge(*gvf_, *map_);                                          // gvf → map
  tbb::flow::make_edge(*map_, *refine_split_);                                 // map → refine
  tbb::flow::make_edge(tbb::flow::output_port<0>(*refine_split_), *refine_walks_);  // a level's walks
  tbb::flow::make_edge(*refine_walks_, *refine_split_);                        // … back to append
  tbb::flow::make_edge(tbb::flow::output_port<1>(*refine_split_), *release_);  // refined: the slot back
  tbb::flow::make_edge(tbb::flow::output_port<0>(*release_), *nodes_[2]);      // → measure
}

// waiting + free_slots → join (reserving: a pair leaves the queue only with a slot) → place;
// release gives the slot back after the pair's last device stage.
void PairStageNodes::place_devices(tbb::flow::graph& g, std::size_t slots_per_device) {
  waiting_ = std::make_unique<tbb::flow::queue_node<PairFlow>>(g);
  free_slots_ = std::make_unique<tbb::flow::queue_node<int>>(g);
  join_ = std::make_unique<tbb::flow::join_node<Placed, tbb::flow::reserving>>(g);
  place_ = std::make_unique<Place>(g, tbb::flow::unlimited,
                                   [this](const Placed& in, Place::output_ports_type& out) { place(in, out); });
  release_ = std::make_unique<Release>(
      g, tbb::flow::unlimited, [this](const PairFlow& p, Release::output_ports_type& out) { release(p, out); });
  health_.assign(devices_.size(), DeviceHealth{});
  tbb::flow::make_edge(tbb::flow::output_port<1>(*place_), *waiting_);
  tbb::flow::make_edge(tbb::flow::output_port<2>(*release_), *waiting_);
  tbb::flow::make_edge(*waiting_, tbb::flow::input_port<0>(*join_));
  tbb::flow::make_edge(*free_slots_, tbb::flow::input_port<1>(*join_));
  tbb::flow::make_edge(*join_, *place_);
  tbb::flow::make_edge(tbb::flow::output_port<1>(*release_), *free_slots_);
  for (std::size_t s = 0; s < std::max<std::size_t>(1, slots_per_device); ++s)
    for (std::size_t d = 0; d < devices_.size(); ++d) free_slots_->try_put(int(d));
}

// A pair and a free slot of device d: on to d's stages, unless d was retired (the slot is
// dropped and the pair waits for another) or the pair already failed on d (the slot goes back).
void PairStageNodes::place(const Placed& in, Place::output_ports_type& out) {
  PairFlow p = std::get<0>(in);
  const int d = std::get<1>(in);
  {
    std::lock_guard<std::mutex> lock(health_mutex_);
    if (health_[std::size_t(d)].retired) {
      std::get<1>(out).try_put(p);
      return;
    }
  }
  if (p.failed_on & (std::uint64_t(1) << d)) {
    std::get<1>(out).try_put(p);
    free_slots_->try_put(d);
    return;
  }
  p.device = d;
  p.failed_before_device = !p.ok();
  std::get<0>(out).try_put(p);
}

// After the pair's last device stage: its slot back (unless its device is retired now) and the
// pair on, or, when its device failed it and another device is in service that it has not
// failed on, the pair back to wait for that device, its device products dropped.
void PairStageNodes::release(const PairFlow& in, Release::output_ports_type& out) {
  PairFlow p = in;
  const std::size_t d = std::size_t(std::max(0, p.device));
  const bool device_failed = !p.ok() && !p.failed_before_device;
  bool retry = false, keep_slot = true;
  {
    std::lock_guard<std::mutex> lock(health_mutex_);
    DeviceHealth& h = health_[d];
    if (!device_failed) {
      if (p.ok()) h.in_a_row = 0;
    } else {
      ++h.failures, ++h.in_a_row, h.last_error = p.error;
      p.failed_on |= std::uint64_t(1) << d;
      std::size_t in_service = 0, untried = 0;
      for (std::size_t k = 0; k < health_.size(); ++k) {
        if (health_[k].retired) continue;
        ++in_service;
        untried += !(p.failed_on & (std::uint64_t(1) << k));
      }
      if (h.in_a_row >= 2 && in_service > 1) h.retired = true, --in_service, keep_slot = false;
      retry = untried > 0 && devices_.size() <= 64;
    }
    if (h.retired) keep_slot = false;
  }
  if (keep_slot) std::get<1>(out).try_put(p.device);
  if (!retry) {
    std::get<0>(out).try_put(p);
    return;
  }
  p.device_errors += (p.device_errors.empty() ? "" : "; ") + std::string("device ") + std::to_string(d) + " (" +
                     devices_[d]->base().device().name + "): " + p.error;
  p.error.clear();
  p.field.reset(), p.mapping.reset(), p.walkways.reset(), p.refining.reset();
  p.device = -1;
  std::get<2>(out).try_put(p);
}

DeviceHealth PairStageNodes::device_health(std::size_t d) const {
  std::lock_guard<std::mutex> lock(health_mutex_);
  return health_.at(d);
}

PairStageNodes::~PairStageNodes() { graph_.wait_for_all(); }

tbb::flow::receiver<PairFlow>& PairStageNodes::input() { return *nodes_.front(); }
tbb::flow::sender<PairFlow>& PairStageNodes::output() { return *nodes_.back(); }

std::size_t PairStageNodes::blocking_waits(const std::string& stage) const {
  return detail::waits_of(stages(), waits_, stage, "pair");
}

void PairStageNodes::run_async(const PairFlow& in, AsyncNode::gateway_type& gateway, std::size_t stage,
                               const Start& start) {
  if (!in.ok()) {
    gateway.try_put(in);
    return;
  }
  const detail::CountBlockingWaits counting(*waits_[stage]);
  const std::string name = stages()[stage].name, enqueue = name + " enqueue";
  const StageSpan span{trace_, enqueue.c_str(), in, devices_, false};
  PairFlow p = in;
  try {
    const int d = std::max(0, p.device);
    detail::start_on_device<PairFlow>(gateway, *devices_.at(std::size_t(d)), trace_, d, name, pair_name,
                                      [&](std::shared_ptr<ContextPool::Lease> lease, std::function<void(PairFlow)> finish) {
                                        start(p, std::move(lease), std::move(finish));
                                      });
  } catch (...) {
    p.error = error_text(std::current_exception());
    gateway.try_put(p);
  }
}

// S's vertices onto T: both walkways made on the pair's device, then the walk (asynchronous).
void PairStageNodes::map_body(const PairFlow& in, AsyncNode::gateway_type& gateway) {
  run_async(in, gateway, kMap, [this](PairFlow& p, std::shared_ptr<ContextPool::Lease> lease,
                                      std::function<void(PairFlow)> finish) {
    const ocl::Context& ctx = *lease->get();
    const PairGeometry& g = *p.geometry;
    const PairField& f = *p.field;
    const double t0 = now_ms();
    auto m = std::make_shared<PairMapping>(map_start(*p.source, *p.alignment));
    p.walkways = std::make_shared<const PairWalkways>(pair_walkways(ctx, f.gvf, g));
    auto start = std::make_shared<const std::vector<Vec3>>(m->source_in_T);
    start_walk(
        completion_, ctx, *p.walkways->onto_T, start, f, g.density_T, mapping_options(*options_, g.max_T),
        [p, m, t0, finish](VertexPaths paths) {
          map_finish(*m, std::move(paths));
          m->t_map = now_ms() - t0;
          PairFlow q = p;
          q.mapping = m;
          finish(q);
        },
        [p, finish](std::exception_ptr e) {
          PairFlow q = p;
          q.error = error_text(e);
          finish(q);
        });
  });
}

// Host half of the refine loop: the last level's walks appended, then the next level's split
// (port 0, to refine_walks) or, when refined, the pair on (port 1).
void PairStageNodes::refine_split_body(const PairFlow& in, RefineSplit::output_ports_type& ports) {
  PairFlow p = in;
  if (p.ok()) {
    const detail::CountBlockingWaits counting(*waits_[kRefine]);
    const StageSpan span{trace_, "refine", p, devices_, false};
    try {
      auto m = std::make_shared<PairMapping>(*p.mapping);
      if (p.refining && p.refining->walked) {
        m->t_back += p.refining->t_back;
        refine_append(*m, p.refining->level, p.refining->onto_T, p.refining->back_to_S);
      }
      std::optional<RefineLevel> level = refine_split(*m, *p.geometry, *options_);
      p.mapping = m;
      p.refining.reset();
      if (level) {
        auto walks = std::make_shared<RefineWalks>();
        walks->level = std::move(*level);
        p.refining = walks;
        std::get<0>(ports).try_put(p);
        return;
      }
    } catch (...) {
      p.error = error_text(std::current_exception());
    }
  }
  p.refining.reset(), p.walkways.reset();
  std::get<1>(ports).try_put(p);
}

// Device half of the refine loop: the level's midpoints onto T, then back onto S.
void PairStageNodes::refine_walks_body(const PairFlow& in, AsyncNode::gateway_type& gateway) {
  run_async(in, gateway, kRefine, [this](PairFlow& p, std::shared_ptr<ContextPool::Lease> lease,
                                         std::function<void(PairFlow)> finish) {
    const ocl::Context& ctx = *lease->get();
    const double t0 = now_ms();
    auto walks = std::make_shared<RefineWalks>(*p.refining);
    const MappingOptions onto_T = mapping_options(*options_, p.geometry->max_T);
    const MappingOptions back_to_S = mapping_options(*options_, p.geometry->max_S);
    auto fail = [p, finish](std::exception_ptr e) {
      PairFlow q = p;
      q.error = error_text(e);
      finish(q);
    };
    auto back = [this, &ctx, p, walks, back_to_S, t0, finish, fail](VertexPaths onto) {
      walks->onto_T = std::move(onto);
      start_walk(completion_, ctx, *p.walkways->back_to_S,
                 std::make_shared<const std::vector<Vec3>>(walks->onto_T.position), *p.field, p.geometry->density_S,
                 back_to_S,
                 [p, walks, t0, finish](VertexPaths paths) {
                   walks->back_to_S = std::move(paths);
                   walks->walked = true;
                   walks->t_back = now_ms() - t0;
                   PairFlow q = p;
                   q.refining = walks;
                   finish(q);
                 },
                 fail);
    };
    start_walk(completion_, ctx, *p.walkways->onto_T, std::make_shared<const std::vector<Vec3>>(walks->level.midpoints),
               *p.field, p.geometry->density_T, onto_T, back, fail);
  });
}

// Enqueues the pair's GVF and returns; the completion thread puts the pair on when it is done.
void PairStageNodes::gvf_body(const PairFlow& in, AsyncNode::gateway_type& gateway) {
  if (in.ok() && options_->gvf.tolerance > 0.0f) {  // an early stop reads residuals on the host: synchronous
    const detail::CountBlockingWaits counting(*waits_[kGvf]);
    gateway.try_put(stage_body([this](PairFlow& q, const ocl::Context* c) {
                      q.field = std::make_shared<const PairField>(gvf_stage(*q.geometry, *options_, c));
                    }, StagePlace::Device, devices_, *waits_[kGvf], trace_, "gvf")(in));
    return;
  }
  run_async(in, gateway, kGvf, [this](PairFlow& p, std::shared_ptr<ContextPool::Lease> lease,
                                      std::function<void(PairFlow)> finish) {
    const double t0 = now_ms();
    const PairGeometry& g = *p.geometry;
    // No host copy of the field: the pair's map and refine stages run on this device (p.device),
    // on contexts that share its buffers.
    std::shared_ptr<GvfPending> pending = enqueue_two_way_gvf(g.density_S, g.active_S, g.density_T, g.active_T,
                                                              options_->gvf, *lease->get(), false);
    const std::string device = lease->get()->device().name;
    completion_.when_complete(pending->commands->done, [p, pending, t0, device, finish](cl_int status) mutable {
      PairFlow q = std::move(p);
      if (status == CL_COMPLETE)
        q.field = std::make_shared<const PairField>(PairField{finish_two_way_gvf(*pending), now_ms() - t0});
      else
        q.error = "the GVF on " + device + " failed: " + ocl::error_name(status);
      pending.reset();  // the event and buffers go before the pair goes on
      finish(q);
    });
  });
}

}  // namespace surfdiff
