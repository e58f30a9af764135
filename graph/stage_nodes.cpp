#include "graph/stage_nodes.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>

#include "graph/clock.hpp"
#include "graph/member_chain.hpp"
#include "opencl/blocking_waits.hpp"
#include "opencl/error.hpp"
#include "opencl/gvf.hpp"
#include "opencl/mapping.hpp"
#include "opencl/regularisation.hpp"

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

namespace {

// Counts this thread's blocking OpenCL calls into a stage's counter while it lives.
struct CountBlockingWaits {
  explicit CountBlockingWaits(std::atomic<std::size_t>& c) { ocl::count_blocking_waits_into(&c); }
  ~CountBlockingWaits() { ocl::count_blocking_waits_into(nullptr); }
};

// Drives a walk (ocl::MapWalk, ocl::RegularisationWalk: start(), then advance() after each
// event until it returns nullptr) from the completion thread: each completed event either
// enqueues the next launch or ends the walk with done (its error, if any) there.
using WalkDone = std::function<void(std::exception_ptr)>;
template <class Walk>
void drive_walk(CompletionThread& completion, std::shared_ptr<Walk> walk, cl_event e, const WalkDone& done,
                const std::string& what) {
  if (!e) {
    done(nullptr);
    return;
  }
  completion.when_complete(e, [&completion, walk, done, what](cl_int status) {
    if (status != CL_COMPLETE) {
      done(std::make_exception_ptr(std::runtime_error(what + " failed: " + ocl::error_name(status))));
      return;
    }
    cl_event next = nullptr;
    try {
      next = walk->advance();
    } catch (...) {
      done(std::current_exception());
      return;
    }
    drive_walk(completion, walk, next, done, what);
  });
}

std::string member_name(const MemberFlow& f) {
  std::string s = "member " + std::to_string(f.member);
  if (f.draft && !f.draft->m.structure.label.empty()) s += " " + f.draft->m.structure.label;
  return s;
}

// A host span of one member stage, recorded when it goes out of scope.
struct MemberSpan {
  Trace* trace;
  const char* name;
  const MemberFlow& f;
  double t0 = trace ? trace->now_us() : 0;
  ~MemberSpan() {
    if (trace) trace->host_span(name, member_name(f), t0, trace->now_us());
  }
};

constexpr std::size_t kMemberInput = 1, kMemberDensity = 2, kMemberSurface = 3, kMemberRegularise = 4,
                      kMemberFinish = 5;  // in MemberStageNodes::stages()

}  // namespace

MemberStageNodes::MemberStageNodes(tbb::flow::graph& g, MemberCache& cache, ContextPool& pool)
    : graph_(g),
      cache_(cache),
      pool_(pool),
      waiting_(cache.size()),
      indexer_(g),
      cache_node_(g, tbb::flow::serial,
                  [this](const Indexed::output_type& in, CacheNode::output_ports_type& ports) { on_input(in, ports); }),
      input_(g, tbb::flow::unlimited, [this](const MemberRequest& r) { return input_body(r); }),
      density_(g, tbb::flow::unlimited,
               [this](const MemberFlow& f, DeviceStep::gateway_type& gw) { density_body(f, gw); }),
      surface_(g, tbb::flow::unlimited, [this](const MemberFlow& f) { return surface_body(f); }),
      regularise_(g, tbb::flow::unlimited,
                  [this](const MemberFlow& f, DeviceStep::gateway_type& gw) { regularise_body(f, gw); }),
      finish_(g, tbb::flow::unlimited, [this](const MemberFlow& f) { return finish_body(f); }) {
  for (std::size_t k = 0; k < stages().size(); ++k) waits_.push_back(std::make_unique<std::atomic<std::size_t>>(0));
  tbb::flow::make_edge(indexer_, cache_node_);
  tbb::flow::make_edge(tbb::flow::output_port<0>(cache_node_), input_);
  tbb::flow::make_edge(input_, density_);
  tbb::flow::make_edge(density_, surface_);
  tbb::flow::make_edge(surface_, regularise_);
  tbb::flow::make_edge(regularise_, finish_);
  tbb::flow::make_edge(finish_, tbb::flow::input_port<1>(indexer_));
}

MemberStageNodes::~MemberStageNodes() { graph_.wait_for_all(); }

tbb::flow::receiver<PairFlow>& MemberStageNodes::input() { return tbb::flow::input_port<0>(indexer_); }
tbb::flow::sender<PairFlow>& MemberStageNodes::output() { return tbb::flow::output_port<1>(cache_node_); }

const std::vector<StageInfo>& MemberStageNodes::stages() {
  static const std::vector<StageInfo> s = {
      {"member_cache", "owns the member products; a pair waits here for its two members", StagePlace::Host},
      {"member_input", "potential (APBS, Coulomb or a map), the surface's atoms, their lattice", StagePlace::Host},
      {"member_density", "Gaussian density on the member's lattice", StagePlace::Device},
      {"member_surface", "marching tetrahedra, the regularisation's plan", StagePlace::Host},
      {"member_regularise", "the regularisation's iterations and the projection onto the level set",
       StagePlace::Device},
      {"member_finish", "the regularised mesh's normals; the member's products", StagePlace::Host},
  };
  return s;
}

std::size_t MemberStageNodes::blocking_waits(const std::string& stage) const {
  for (std::size_t k = 0; k < stages().size(); ++k)
    if (stages()[k].name == stage) return waits_[k]->load();
  throw std::invalid_argument("no member stage '" + stage + "'");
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

MemberFlow MemberStageNodes::input_body(const MemberRequest& r) {
  MemberFlow f;
  f.member = r.member;
  const CountBlockingWaits counting(*waits_[kMemberInput]);
  const MemberSpan span{trace_, "member_input", f};
  try {
    const MemberRecipe& recipe = cache_.recipe();
    f.draft = std::make_shared<MemberDraft>();
    member_input(*f.draft, recipe.structure(r.member), *recipe.options, "");
  } catch (...) {
    f.error = std::current_exception();
  }
  return f;
}

void MemberStageNodes::run_async(const MemberFlow& in, DeviceStep::gateway_type& gateway, std::size_t stage,
                                 const Start& start) {
  if (!in.ok()) {
    gateway.try_put(in);
    return;
  }
  const CountBlockingWaits counting(*waits_[stage]);
  const std::string name = stages()[stage].name, enqueue = name + " enqueue";
  MemberFlow f = in;
  const MemberSpan span{trace_, enqueue.c_str(), f};
  try {
    std::shared_ptr<ContextPool::Lease> lease(new ContextPool::Lease(pool_.acquire()));
    const double t0_us = trace_ ? trace_->now_us() : 0;
    gateway.reserve_wait();
    try {
      start(f, *lease->get(), [this, &gateway, lease, t0_us, name](MemberFlow done) {
        if (trace_)
          trace_->device_span(0, lease->get()->device().name, name.c_str(), member_name(done), t0_us,
                              trace_->now_us());
        gateway.try_put(done);
        gateway.release_wait();
      });
    } catch (...) {
      gateway.release_wait();
      throw;
    }
  } catch (...) {
    f.error = std::current_exception();
    gateway.try_put(f);
  }
}

// The density enqueued; its completion puts the member on.
void MemberStageNodes::density_body(const MemberFlow& in, DeviceStep::gateway_type& gateway) {
  run_async(in, gateway, kMemberDensity, [this](MemberFlow& f, const ocl::Context& ctx, Done done) {
    MemberDraft& d = *f.draft;
    d.density = enqueue_gaussian_density(d.m.atoms, d.lattice, cache_.recipe().options->density, ctx);
    d.t_enqueued = now_ms();
    const std::string device = ctx.device().name;
    completion_.when_complete(d.density->done, [f, device, done](cl_int status) {
      MemberFlow g = f;
      if (status == CL_COMPLETE)
        g.draft->m.t_vol += now_ms() - g.draft->t_enqueued;
      else
        g.error = std::make_exception_ptr(
            std::runtime_error("the density on " + device + " failed: " + ocl::error_name(status)));
      done(g);
    });
  });
}

MemberFlow MemberStageNodes::surface_body(MemberFlow f) {
  if (!f.ok()) return f;
  const CountBlockingWaits counting(*waits_[kMemberSurface]);
  const MemberSpan span{trace_, "member_surface", f};
  try {
    member_surface(*f.draft, *cache_.recipe().options);
  } catch (...) {
    f.error = std::current_exception();
  }
  return f;
}

// The regularisation's iterations, driven from the completion thread round trip by round trip.
void MemberStageNodes::regularise_body(const MemberFlow& in, DeviceStep::gateway_type& gateway) {
  if (in.ok() && !in.draft->regularisation.iterate) {  // nothing to iterate
    gateway.try_put(in);
    return;
  }
  run_async(in, gateway, kMemberRegularise, [this](MemberFlow& f, const ocl::Context& ctx, Done done) {
    MemberDraft& d = *f.draft;
    RegularisationPlan& r = d.regularisation;
    auto walk = std::make_shared<ocl::RegularisationWalk>(ctx, r.pos4, r.start, r.nb, r.packed_lattice(), r.params);
    d.t_enqueued = now_ms();
    const cl_event first = walk->start();
    drive_walk(completion_, walk, first, [f, walk, done](std::exception_ptr error) {
      MemberFlow g = f;
      if (error) {
        g.error = error;
      } else {
        g.draft->regularised = walk->run();
        g.draft->m.t_mesh += now_ms() - g.draft->t_enqueued;
      }
      done(g);
    }, "the regularisation on " + ctx.device().name);
  });
}

MemberMessage MemberStageNodes::finish_body(const MemberFlow& f) {
  MemberMessage m;
  m.member = f.member;
  m.error = f.error;
  if (!f.ok()) return m;
  const CountBlockingWaits counting(*waits_[kMemberFinish]);
  const MemberSpan span{trace_, "member_finish", f};
  try {
    MemberProducts products = member_finish(*f.draft);
    const MemberRecipe& recipe = cache_.recipe();
    if (recipe.finish) recipe.finish(f.member, products);
    m.products = std::make_shared<const MemberProducts>(std::move(products));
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

// Starts the walk of start on reach's walkway; then(paths) runs on the completion thread.
void start_walk(CompletionThread& completion, const ocl::Context& ctx, const ocl::Buffer& walkway,
                std::shared_ptr<const std::vector<Vec3>> start, const PairField& f, const ScalarField& reach,
                const MappingOptions& mo, std::function<void(VertexPaths)> then, std::function<void(std::exception_ptr)> fail) {
  const DeviceWalk w = device_walk(*start, f.gvf, reach, mo);
  auto walk = std::make_shared<ocl::MapWalk>(ctx, w.grid, walkway, w.xyz, w.schedule);
  const cl_event first = walk->start();
  drive_walk(completion, walk, first, [walk, start, then, fail](std::exception_ptr error) {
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
  for (std::size_t k = 0; k < stages().size(); ++k)
    if (stages()[k].name == stage) return waits_[k]->load();
  throw std::invalid_argument("no pair stage '" + stage + "'");
}

void PairStageNodes::run_async(const PairFlow& in, AsyncNode::gateway_type& gateway, std::size_t stage,
                               const Start& start) {
  if (!in.ok()) {
    gateway.try_put(in);
    return;
  }
  const CountBlockingWaits counting(*waits_[stage]);
  const std::string name = stages()[stage].name, enqueue = name + " enqueue";
  const StageSpan span{trace_, enqueue.c_str(), in, devices_, false};
  PairFlow p = in;
  try {
    ContextPool& pool = *devices_.at(std::size_t(std::max(0, p.device)));
    std::shared_ptr<ContextPool::Lease> lease(new ContextPool::Lease(pool.acquire()));
    const double t0_us = trace_ ? trace_->now_us() : 0;
    gateway.reserve_wait();
    try {
      start(p, lease, [this, &gateway, lease, t0_us, name](PairFlow q) {
        if (trace_)
          trace_->device_span(std::max(0, q.device), lease->get()->device().name, name.c_str(), pair_name(q), t0_us,
                              trace_->now_us());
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

// S's vertices onto T: both walkways made on the pair's device, then the walk (asynchronous).
void PairStageNodes::map_body(const PairFlow& in, AsyncNode::gateway_type& gateway) {
  run_async(in, gateway, kMap, [this](PairFlow& p, std::shared_ptr<ContextPool::Lease> lease,
                                      std::function<void(PairFlow)> finish) {
    const ocl::Context& ctx = *lease->get();
    const PairGeometry& g = *p.geometry;
    const PairField& f = *p.field;
    const double t0 = now_ms();
    auto m = std::make_shared<PairMapping>(map_start(*p.source, *p.alignment));
    p.walkways = std::make_shared<const PairWalkways>(
        PairWalkways{device_walkway(ctx, f.gvf, g.density_T), device_walkway(ctx, f.gvf, g.density_S)});
    auto start = std::make_shared<const std::vector<Vec3>>(m->source_in_T);
    start_walk(
        completion_, ctx, p.walkways->onto_T, start, f, g.density_T, mapping_options(*options_),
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
    const CountBlockingWaits counting(*waits_[kRefine]);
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
    const MappingOptions mo = mapping_options(*options_);
    auto fail = [p, finish](std::exception_ptr e) {
      PairFlow q = p;
      q.error = error_text(e);
      finish(q);
    };
    auto back = [this, &ctx, p, walks, mo, t0, finish, fail](VertexPaths onto) {
      walks->onto_T = std::move(onto);
      start_walk(completion_, ctx, p.walkways->back_to_S,
                 std::make_shared<const std::vector<Vec3>>(walks->onto_T.position), *p.field, p.geometry->density_S, mo,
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
    start_walk(completion_, ctx, p.walkways->onto_T, std::make_shared<const std::vector<Vec3>>(walks->level.midpoints),
               *p.field, p.geometry->density_T, mo, back, fail);
  });
}

// Enqueues the pair's GVF and returns; the completion thread puts the pair on when it is done.
void PairStageNodes::gvf_body(const PairFlow& in, AsyncNode::gateway_type& gateway) {
  if (in.ok() && options_->gvf.tolerance > 0.0f) {  // an early stop reads residuals on the host: synchronous
    const CountBlockingWaits counting(*waits_[kGvf]);
    gateway.try_put(stage_body([this](PairFlow& q, const ocl::Context* c) {
                      q.field = std::make_shared<const PairField>(gvf_stage(*q.geometry, *options_, c));
                    }, StagePlace::Device, devices_, *waits_[kGvf], trace_, "gvf")(in));
    return;
  }
  run_async(in, gateway, kGvf, [this](PairFlow& p, std::shared_ptr<ContextPool::Lease> lease,
                                      std::function<void(PairFlow)> finish) {
    const double t0 = now_ms();
    const PairGeometry& g = *p.geometry;
    std::shared_ptr<GvfPending> pending = enqueue_two_way_gvf(g.density_S, g.active_S, g.density_T, g.active_T,
                                                              options_->gvf, *lease->get());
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
