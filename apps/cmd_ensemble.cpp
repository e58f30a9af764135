// surfdiff ensemble INPUTS... -o DIR: all-pairs matrices over an ensemble, on the flow graph.
#include <cstdio>
#include <exception>
#include <memory>
#include <thread>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "graph/ensemble.hpp"
#include "graph/ensemble_inputs.hpp"
#include "graph/shard.hpp"
#include "graph/viewer_node.hpp"
#include "nodes/atomic_file.hpp"
#include "nodes/error.hpp"
#include "opencl/context.hpp"
#include "render/viewer.hpp"

namespace surfdiff::app {

namespace {
struct Args {
  EnsembleCommandOptions ensemble;
  std::string dot, shard, trace;
  bool view = false;            // --view: the live viewer window while the ensemble runs
  std::string view_screenshot;  // --screenshot F: PNG of the window after --view-frames frames
  int view_frames = 0;          // --view-frames N: close the window after N frames, run on
};

// --view: the ensemble on a background thread, the live viewer (graph/viewer_node.hpp) on this
// one. Closing the window early interrupts the ensemble (pairs in flight finish); with
// --view-frames the window goes after N frames and the ensemble runs to its end.
EnsembleSummary run_with_viewer(EnsembleGraph& graph, const Args& a, const std::shared_ptr<ocl::Context>& ctx,
                                Interrupter& interrupter, bool& window_closed) {
  auto live = make_live_matrix(graph.members());
  std::unique_ptr<ViewerNode> node = make_viewer_node(graph.graph(), live);
  tbb::flow::make_edge(graph.finished(), *node);
  render::ViewerOptions vo;
  vo.live = live;
  vo.frames = a.view_frames;
  vo.screenshot = a.view_screenshot;
  const std::string dir = a.ensemble.output;
  std::shared_ptr<ocl::Context> click_ctx = ctx ? ctx->fork() : nullptr;  // its own queue
  vo.compute_pair = [dir, click_ctx](std::size_t i, std::size_t j) {
    return compute_ensemble_pair(dir, i, j, click_ctx.get());
  };
  EnsembleSummary s;
  std::exception_ptr failure;
  std::thread worker([&] {
    try {
      s = graph.run(&interrupter);
      live->finish(s.interrupted ? "interrupted" : "finished: " + std::to_string(s.computed) + " pairs computed");
    } catch (...) {
      failure = std::current_exception();
      live->finish("failed");
    }
  });
  try {
    render::run_viewer(dir, vo, &window_closed);
    if (window_closed && !live->finished()) interrupter.interrupt();
  } catch (...) {
    interrupter.interrupt();
    worker.join();
    throw;
  }
  if (!vo.screenshot.empty()) std::printf("wrote %s\n", vo.screenshot.c_str());
  worker.join();
  if (failure) std::rethrow_exception(failure);
  return s;
}

int run_ensemble(Args& a) {
  EnsembleOptions o;
  std::vector<Structure> members = a.ensemble.resolve(o);
  if (a.view && !a.shard.empty()) throw InputError("--view", "cannot be combined with --shard");
  if (a.view_frames < 0) throw InputError("--view-frames", "must be >= 0");
  if ((a.view_frames > 0 || !a.view_screenshot.empty()) && !a.view)
    throw InputError(a.view_frames > 0 ? "--view-frames" : "--screenshot", "needs --view");
  if (!a.view_screenshot.empty() && a.view_frames == 0)
    throw InputError("--screenshot", "needs --view-frames N (the frame to save)");
  if (!a.shard.empty()) {
    // Shard K/N: only the pairs it owns (by global pair id), its own journal, no matrices
    // (`surfdiff merge DIR` builds them from all shards' journals).
    const ShardSpec spec = parse_shard(a.shard);
    o.owns = shard_owner(spec, members.size(), o);
    o.journal_file = shard_journal_name(spec);
    o.write_outputs = false;
  }

  o.trace_file = a.trace;
  const std::vector<std::shared_ptr<ocl::Context>> devices = opencl_contexts(a.ensemble.options.surface.device);
  const std::shared_ptr<ocl::Context>& ctx = devices.front();
  EnsembleGraph graph(std::move(members), o, a.ensemble.output, devices);
  if (!a.dot.empty()) write_file_atomically(a.dot, graph.dot());
  Interrupter interrupter;
  Interrupter::install_signal_handlers(&interrupter);
  EnsembleSummary s;
  bool window_closed = false;
  if (a.view) {
    s = run_with_viewer(graph, a, ctx, interrupter, window_closed);
  } else {
    s = graph.run(&interrupter);
  }
  Interrupter::install_signal_handlers(nullptr);

  std::printf("%zu members, %zu pairs planned: %zu computed now, %zu from the journal, %zu failed\n",
              graph.members().size(), s.planned, s.computed, s.resumed, s.failed);
  std::printf("wall %.1f s, %.2f pairs/s, %d threads, at most %zu of %zu pairs in flight, peak RSS %.0f MB\n",
              s.wall_s, s.pairs_per_s, s.threads, s.peak_in_flight, s.max_in_flight, s.peak_rss_mb);
  if (devices.size() > 1 || !a.trace.empty())
    for (std::size_t d = 0; d < devices.size(); ++d) {
      std::printf("device %d (%s): %zu pairs", devices[d]->device().index, devices[d]->device().name.c_str(),
                  s.device_pairs[d]);
      if (d < s.device_busy.size()) std::printf(", busy %.0f %% of the wall time", 100 * s.device_busy[d]);
      if (d < s.device_retired.size() && s.device_retired[d]) std::printf(", retired after failing pairs (summary.json says why)");
      std::printf("\n");
    }
  if (!a.trace.empty()) std::printf("trace written to %s\n", a.trace.c_str());
  if (a.shard.empty())
    std::printf("wrote %s/{D_phi,D_sign,G,...}.csv, *_sym.csv, summary.json, journal.jsonl\n", a.ensemble.output.c_str());
  else
    std::printf("wrote %s/%s (shard %s; surfdiff merge %s builds the matrices)\n", a.ensemble.output.c_str(),
                shard_journal_name(parse_shard(a.shard)).c_str(), a.shard.c_str(), a.ensemble.output.c_str());
  if (s.interrupted && window_closed && Interrupter::last_signal() == 0) {
    std::fprintf(stderr, "surfdiff: the viewer window was closed after %zu pairs; resume with --resume\n", s.computed);
    return 0;
  }
  if (s.interrupted) {
    std::fprintf(stderr, "surfdiff: interrupted by signal %d after %zu pairs; resume with --resume\n",
                 Interrupter::last_signal(), s.computed);
    return 128 + Interrupter::last_signal();
  }
  return 0;
}
}  // namespace

Runner add_ensemble_command(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("ensemble", "All-pairs comparison of an ensemble (matrices per descriptor)");
  add_ensemble_options(*cmd, args->ensemble);
  cmd->add_option("--dot", args->dot, "Write the flow graph as Graphviz DOT");
  cmd->add_option("--trace", args->trace, "Write a Chrome trace-event JSON of the run (Perfetto, chrome://tracing)");
  cmd->add_option("--shard", args->shard, "Compute only shard K of N (K/N) into DIR/journal.shardK-of-N.jsonl");
  cmd->add_flag("--view", args->view, "Open the live viewer: the matrices fill as pairs finish (needs a display)");
  cmd->add_option("--view-frames", args->view_frames,
                  "With --view: close the window after N frames and run on to the end (0: until closed)");
  cmd->add_option("--screenshot", args->view_screenshot, "With --view: save the window as PNG after --view-frames frames");
  return [args]() { return run_ensemble(*args); };
}

}  // namespace surfdiff::app
