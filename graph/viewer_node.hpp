// The live viewer as a node of the flow graph: finished pairs fill the viewer's live matrix.
#pragma once

// The viewer's side of the ensemble graph (SPEC §11): a function_node that writes each finished
// PairRecord into a render::LiveMatrix (attach it to EnsembleGraph::finished() or to any graph
// that produces PairRecords), and the on-demand pair computation behind a click on a cell whose
// DIR/pairs/<i>_<j>/ is not stored. Library surfdiff_graph_view (graph + render), so that the
// installed surfdiff_graph stays free of OpenGL.

#include <memory>
#include <string>
#include <vector>

#include <tbb/flow_graph.h>

#include "graph/journal.hpp"
#include "nodes/structure.hpp"
#include "render/live_matrix.hpp"

namespace surfdiff {
namespace ocl {
class Context;
}

using ViewerNode = tbb::flow::function_node<PairRecord, tbb::flow::continue_msg>;

// A live matrix for these members with one matrix per PairRecord::descriptor_names().
std::shared_ptr<render::LiveMatrix> make_live_matrix(const std::vector<Structure>& members);

// The node (concurrency unlimited: LiveMatrix is thread-safe) that sets cell (source, target)
// of live to the record's descriptors (NaN for a failed pair) and its status to "n pairs
// finished". A record outside the matrix is ignored.
std::unique_ptr<ViewerNode> make_viewer_node(tbb::flow::graph& g, std::shared_ptr<render::LiveMatrix> live);

// Computes the pair (source i, target j) of the ensemble in dir and writes DIR/pairs/<i>_<j>/
// (result.json, mapped.ply), as `ensemble --save-pairs` would; returns that directory. The
// members and parameters come from DIR/journal.jsonl's header, else DIR/summary.json ("paths",
// "members", "parameters"). The pair runs through the ensemble's stage nodes on a small graph of
// its own (compare_on_stage_graph, graph/pair_graph.hpp) on a fork of ctx, and the call waits
// for it: the viewer calls it off its render thread (render/viewer_ensemble.hpp). Throws
// InputError(dir or the member's path, ...) when neither file can be read, i or j is no member,
// the member cannot be re-read, the ensemble compared a custom attribute that cannot be
// rebuilt, or ctx is null; std::runtime_error with the failing stage's error.
std::string compute_ensemble_pair(const std::string& dir, std::size_t i, std::size_t j, const ocl::Context* ctx);

}  // namespace surfdiff
