#include "graph/pair_graph.hpp"

#include <algorithm>
#include <stdexcept>

#include <tbb/flow_graph.h>

#include "graph/context_pool.hpp"
#include "graph/member_cache.hpp"
#include "graph/stage_nodes.hpp"

namespace surfdiff {

//   try_put(task) → member_cache ⇄ member_products → align … measure → keep (serial)
PairResult compare_on_stage_graph(std::vector<Structure> members, PairTask task, const PairOptions& o,
                                  std::shared_ptr<ocl::Context> ctx) {
  if (!ctx) throw std::invalid_argument("compare_on_stage_graph: no OpenCL context");
  if (task.source >= members.size() || task.target >= members.size())
    throw std::invalid_argument("compare_on_stage_graph: no member " +
                                std::to_string(std::max(task.source, task.target)));
  const std::size_t n = members.size();
  MemberCache cache(n, prepare_members(std::move(members), o), 2);
  ContextPool pool(std::move(ctx));
  PairFlow out;
  {
    tbb::flow::graph g;
    MemberStageNodes member_stages(g, cache, pool);
    PairStageNodes pair_stages(g, o, pool);
    tbb::flow::function_node<PairFlow, tbb::flow::continue_msg> keep(g, tbb::flow::serial, [&out](const PairFlow& p) {
      out = p;
      return tbb::flow::continue_msg();
    });
    tbb::flow::make_edge(member_stages.output(), pair_stages.input());
    tbb::flow::make_edge(pair_stages.output(), keep);
    PairFlow in;
    in.task = task;
    member_stages.input().try_put(in);
    g.wait_for_all();
  }
  if (!out.ok()) throw std::runtime_error(out.error);
  if (!out.result) throw std::runtime_error("compare_on_stage_graph: the pair left the graph without a result");
  return *out.result;
}

}  // namespace surfdiff
