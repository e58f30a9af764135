// The member and pair stages as flow-graph nodes on a graph of the test's own: the same results
// as compare_pair, errors as values, each member computed once and shared through the graph.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>

#include <tbb/flow_graph.h>

#include "graph/ensemble.hpp"
#include "graph/matrix_output.hpp"
#include "graph/stage_nodes.hpp"
#include "opencl/blocking_waits.hpp"
#include "opencl/context.hpp"
#include "opencl/gvf.hpp"
#include "opencl/pocl_launches.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

PairFlow flow(PairTask task, std::shared_ptr<const MemberProducts> S, std::shared_ptr<const MemberProducts> T) {
  PairFlow p;
  p.task = task;
  p.source = std::move(S), p.target = std::move(T);
  return p;
}

PairOptions fast_options() {
  PairOptions o;
  o.density.spacing = 1.5f;
  return o;
}

Structure member(const std::string& name) { return read_structures(test::data("zinc_fingers/" + name + ".pdb")).at(0); }

// Collects what leaves a sender, keyed by (source, target).
struct Sink {
  std::mutex mutex;
  std::map<std::pair<std::size_t, std::size_t>, PairFlow> got;
  tbb::flow::function_node<PairFlow, tbb::flow::continue_msg> node;
  explicit Sink(tbb::flow::graph& g)
      : node(g, tbb::flow::unlimited, [this](const PairFlow& p) {
          std::lock_guard<std::mutex> lock(mutex);
          got[{p.task.source, p.task.target}] = p;
          return tbb::flow::continue_msg();
        }) {}
};

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

TEST(StageNodes, PairStagesOnOwnGraphGiveComparePairsResultsAndFailuresAsValues) {
  const PairOptions o = fast_options();
  auto ctx = ocl::Context::create("auto");
  auto S = std::make_shared<const MemberProducts>(prepare_member(member("1ard"), o, "", ctx.get()));
  auto T = std::make_shared<const MemberProducts>(prepare_member(member("1znf"), o, "", ctx.get()));
  const PairResult st = compare_pair(*S, *T, o, ctx.get(), false);
  const PairResult ts = compare_pair(*T, *S, o, ctx.get(), false);

  PairOptions tiny = o;
  tiny.density.max_voxels = 1000;  // every pair lattice is larger: the lattice stage fails
  tbb::flow::graph g;
  ContextPool pool(ctx);
  PairStageNodes stages(g, o, pool), failing(g, tiny, pool);
  Sink sink(g);
  tbb::flow::make_edge(stages.output(), sink.node);
  tbb::flow::make_edge(failing.output(), sink.node);
  stages.input().try_put(flow({0, 1}, S, T));
  stages.input().try_put(flow({1, 0}, T, S));
  failing.input().try_put(flow({0, 0}, S, S));
  g.wait_for_all();

  ASSERT_EQ(sink.got.size(), 3u);
  const std::vector<std::pair<std::pair<std::size_t, std::size_t>, const PairResult*>> expected = {{{0, 1}, &st},
                                                                                                  {{1, 0}, &ts}};
  for (const auto& [key, ref] : expected) {
    const PairFlow& p = sink.got.at(key);
    ASSERT_TRUE(p.ok()) << p.error;
    ASSERT_TRUE(p.result);
    EXPECT_TRUE(same_bytes(p.result->mapped.positions, ref->mapped.positions));
    EXPECT_TRUE(same_bytes(p.result->source_positions, ref->source_positions));
    EXPECT_EQ(p.result->global.G, ref->global.G);
    EXPECT_EQ(p.result->global.unmapped_fraction, ref->global.unmapped_fraction);
    EXPECT_EQ(p.result->gvf_iterations, ref->gvf_iterations);
    EXPECT_FALSE(p.geometry || p.field || p.mapping) << "intermediate products are released after measure";
  }
  const PairFlow& bad = sink.got.at({0, 0});
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.error.find("--max-voxels"), std::string::npos) << bad.error;
  EXPECT_TRUE(bad.alignment) << "align ran";
  EXPECT_FALSE(bad.field || bad.mapping || bad.result) << "the stages after the failing one passed it on";
}

TEST(StageNodes, MemberStagesComputeEachMemberOnceAndPassItsErrorToItsPairs) {
  const PairOptions o = fast_options();
  std::vector<Structure> members = {member("1ard"), member("1znf"), member("5znf")};
  std::vector<int> calls(members.size(), 0);
  MemberRecipe recipe;
  recipe.structure = [&](std::size_t i) -> const Structure& {
    ++calls[i];  // member_input may run members at once, each at most once
    if (i == 2) throw std::runtime_error("member 2 refuses");
    return members[i];
  };
  recipe.options = std::make_shared<const PairOptions>(o);
  MemberCache cache(members.size(), recipe, 8);
  tbb::flow::graph g;
  ContextPool pool(ocl::Context::create("auto"));
  MemberStageNodes stages(g, cache, pool);
  Sink sink(g);
  tbb::flow::make_edge(stages.output(), sink.node);
  for (std::size_t s = 0; s < 3; ++s)
    for (std::size_t t = 0; t < 3; ++t) stages.input().try_put(flow({s, t}, nullptr, nullptr));
  g.wait_for_all();

  ASSERT_EQ(sink.got.size(), 9u);
  EXPECT_EQ(calls, (std::vector<int>{1, 1, 1}));
  for (const auto& [key, p] : sink.got) {
    if (key.first == 2 || key.second == 2) {
      EXPECT_EQ(p.error, "member 2 refuses") << key.first << "," << key.second;
      continue;
    }
    ASSERT_TRUE(p.ok()) << p.error;
    EXPECT_EQ(p.source->structure.label, members[key.first].label);
    EXPECT_EQ(p.target->structure.label, members[key.second].label);
  }
  EXPECT_EQ(sink.got.at({0, 1}).source, sink.got.at({1, 0}).target) << "one shared copy of member 0";
  // The stages' products are prepare_member's, bit for bit, and no member stage waited.
  for (std::size_t i = 0; i < 2; ++i) {
    const MemberProducts ref = prepare_member(members[i], o, "", pool.base().fork().get());
    const MemberProducts& got = *sink.got.at({i, i}).source;
    EXPECT_TRUE(same_bytes(got.density.field.values, ref.density.field.values)) << i;
    EXPECT_TRUE(same_bytes(got.surface.mesh.positions, ref.surface.mesh.positions)) << i;
    EXPECT_TRUE(same_bytes(got.surface.mesh.normals, ref.surface.mesh.normals)) << i;
    EXPECT_EQ(got.regularisation.iterations, ref.regularisation.iterations);
    EXPECT_EQ(got.regularisation.frozen, ref.regularisation.frozen);
    EXPECT_GT(got.t_vol, 0.0);
    EXPECT_GT(got.t_mesh, 0.0);
  }
  for (const StageInfo& stage : MemberStageNodes::stages())
    if (stage.name != "member_cache") {
      EXPECT_EQ(stages.blocking_waits(stage.name), 0u) << stage.name;
    }
  EXPECT_THROW(stages.blocking_waits("nonsense"), std::invalid_argument);
}

// No worker waits for a device: gvf, map and the refine walks enqueue and complete through
// event callbacks, the host stages make no OpenCL call at all.
TEST(StageNodes, NoPairStageMakesABlockingOpenCLWait) {
  const PairOptions o = fast_options();
  auto ctx = ocl::Context::create("auto");
  auto S = std::make_shared<const MemberProducts>(prepare_member(member("1ard"), o, "", ctx.get()));
  auto T = std::make_shared<const MemberProducts>(prepare_member(member("5znf"), o, "", ctx.get()));
  tbb::flow::graph g;
  ContextPool pool(ctx);
  PairStageNodes stages(g, o, pool);
  Sink sink(g);
  tbb::flow::make_edge(stages.output(), sink.node);
  for (int k = 0; k < 3; ++k) stages.input().try_put(flow({std::size_t(k), 1}, S, T));
  g.wait_for_all();
  ASSERT_EQ(sink.got.size(), 3u);
  for (const auto& [key, p] : sink.got) ASSERT_TRUE(p.ok()) << p.error;
  for (const StageInfo& stage : PairStageNodes::stages()) {
    EXPECT_EQ(stages.blocking_waits(stage.name), 0u) << stage.name;
  }
  // PoCL's own wait (a launch wider than any before of its kernel, opencl/pocl_launches.hpp)
  // comes only with new widths: the same pairs again make no launch alone.
  const std::size_t alone_before = ocl::pocl_launches_made_alone();
  for (int k = 3; k < 6; ++k) stages.input().try_put(flow({std::size_t(k), 1}, S, T));
  g.wait_for_all();
  ASSERT_EQ(sink.got.size(), 6u);
  EXPECT_EQ(ocl::pocl_launches_made_alone(), alone_before);
  // The same pairs through compare_pair's synchronous stages wait: the hook does count.
  std::atomic<std::size_t> synchronous{0};
  ocl::count_blocking_waits_into(&synchronous);
  (void)compare_pair(*S, *T, o, ctx.get(), false);
  ocl::count_blocking_waits_into(nullptr);
  EXPECT_GT(synchronous.load(), 0u);
  EXPECT_THROW(stages.blocking_waits("nonsense"), std::invalid_argument);
}

TEST(StageNodes, EnqueuedGvfEqualsTheSynchronousOneBitForBit) {
  const PairOptions o = fast_options();
  auto ctx = ocl::Context::create("auto");
  const MemberProducts S = prepare_member(member("1ard"), o, "", ctx.get());
  const MemberProducts T = prepare_member(member("1znf"), o, "", ctx.get());
  const PairAlignment a = align_stage(S, T, o);
  const PairGeometry geo = lattice_stage(S, T, a, o);
  const GvfField sync = two_way_gvf(geo.density_S, geo.active_S, geo.density_T, geo.active_T, o.gvf, ctx.get());
  auto pending = enqueue_two_way_gvf(geo.density_S, geo.active_S, geo.density_T, geo.active_T, o.gvf, *ctx);
  cl_event done = pending->commands->done;
  ASSERT_EQ(clWaitForEvents(1, &done), CL_SUCCESS);
  const GvfField async = finish_two_way_gvf(*pending);
  ASSERT_EQ(async.v.size(), sync.v.size());
  EXPECT_EQ(std::memcmp(async.v.data(), sync.v.data(), sync.v.size() * sizeof(float)), 0);
  EXPECT_EQ(async.iterations, sync.iterations);
  EXPECT_EQ(std::memcmp(&async.residual, &sync.residual, sizeof(float)), 0);
  EXPECT_EQ(async.border_source, sync.border_source);
  EXPECT_EQ(async.border_target, sync.border_target);
  EXPECT_EQ(async.border_both, sync.border_both);
  ASSERT_TRUE(async.device);
  GvfOptions early = o.gvf;
  early.tolerance = 1e-3f;
  EXPECT_THROW(enqueue_two_way_gvf(geo.density_S, geo.active_S, geo.density_T, geo.active_T, early, *ctx), ocl::Error);
}

// How the memory budget is shared, on members of the 1m40 XTC frames' size (4061 atoms; the
// paper-scale bench runs its 101 frames): half of it beyond the base to the member cache, the
// pairs in flight from the rest (at most threads + 1), at least two members and one pair.
TEST(MemoryPlan, HalfToTheCacheThePairsFromTheRest) {
  const Structure frame = read_structures(test::data("md_trajectories/1m40_sim.pdb")).at(0);
  const std::vector<Structure> members(101, frame);
  EnsembleOptions o;
  o.pair.density.spacing = 1.0f;
  const double m = estimate_member_mb(frame, o.pair.density), p = estimate_pair_mb(frame, o.pair.density);
  ASSERT_GT(m, 8.0);
  ASSERT_GT(p, m);
  const double room = o.memory_budget_mb - 150;
  // The default budget: floor(room / 2m) members (88 of the 101 here), three pairs on 2 threads.
  MemoryPlan plan = plan_memory(members, o, 2);
  EXPECT_EQ(plan.cache, std::size_t(std::floor(0.5 * room / m)));
  EXPECT_LT(plan.cache, 101u);
  EXPECT_EQ(plan.in_flight, 3u);
  // Sixteen threads: as many pairs as the other half holds, at most 17.
  plan = plan_memory(members, o, 16);
  EXPECT_EQ(plan.in_flight, std::min<std::size_t>(17, std::size_t(std::floor((room - double(plan.cache) * m) / p))));
  // Room for 30.5 members in half: 30 cached.
  o.memory_budget_mb = 150 + 61 * m;
  EXPECT_EQ(plan_memory(members, o, 2).cache, 30u);
  // Too small a budget: two members and one pair all the same.
  o.memory_budget_mb = 200;
  plan = plan_memory(members, o, 2);
  EXPECT_EQ(plan.cache, 2u);
  EXPECT_EQ(plan.in_flight, 1u);
  // The user's counts are kept, and no more members than there are.
  o.memory_budget_mb = 2048, o.member_cache = 5, o.max_in_flight = 7;
  plan = plan_memory(members, o, 2);
  EXPECT_EQ(plan.cache, 5u);
  EXPECT_EQ(plan.in_flight, 7u);
  o.member_cache = 500;
  EXPECT_EQ(plan_memory(members, o, 2).cache, 101u);
}
