// One pair through the stage nodes on a flow graph of its own (the viewer's on-demand pair).
#pragma once

#include <memory>
#include <vector>

#include "graph/pair_chain.hpp"     // for PairOptions, PairResult
#include "graph/stage_messages.hpp"  // for PairTask

namespace surfdiff {
namespace ocl {
class Context;
}

// Compares members[task.source] onto members[task.target] (the same member when they are equal:
// prepared once) through MemberStageNodes and PairStageNodes on a tbb::flow::graph that the
// call builds, runs to wait_for_all() and destroys: the calling thread waits, so a GUI calls it
// from a thread of its own. The result equals compare_pair(prepare_member(S), prepare_member(T),
// o, ctx, false) bit for bit (the same stages in the same order). A stage's error, which the
// graph carries as a value, is thrown here as std::runtime_error; std::invalid_argument when
// ctx is null or a member index is outside members. The stages fork their own queues from ctx.
PairResult compare_on_stage_graph(std::vector<Structure> members, PairTask task, const PairOptions& o,
                                  std::shared_ptr<ocl::Context> ctx);

}  // namespace surfdiff
