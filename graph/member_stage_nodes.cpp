#include "graph/stage_nodes.hpp"

#include <utility>

#include "graph/clock.hpp"
#include "graph/device_stage.hpp"
#include "graph/member_chain.hpp"
#include "opencl/regularisation.hpp"

namespace surfdiff {

namespace {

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
  return detail::waits_of(stages(), waits_, stage, "member");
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
  const detail::CountBlockingWaits counting(*waits_[kMemberInput]);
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
  const detail::CountBlockingWaits counting(*waits_[stage]);
  const std::string name = stages()[stage].name, enqueue = name + " enqueue";
  MemberFlow f = in;
  const MemberSpan span{trace_, enqueue.c_str(), f};
  try {
    detail::start_on_device<MemberFlow>(gateway, pool_, trace_, 0, name, member_name,
                                        [&](std::shared_ptr<ContextPool::Lease> lease, Done done) {
                                          start(f, *lease->get(), std::move(done));
                                        });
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
  const detail::CountBlockingWaits counting(*waits_[kMemberSurface]);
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
    detail::drive_walk(completion_, walk, first, [f, walk, done](std::exception_ptr error) {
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
  const detail::CountBlockingWaits counting(*waits_[kMemberFinish]);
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

}  // namespace surfdiff
