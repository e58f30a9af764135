// stream_frames: every frame of a trajectory compared against its first, on every OpenCL device,
// through surfdiff's stage nodes on a flow graph of our own (docs/framework.md).
//
//   frames (ours) ─▶ limiter ─▶ member_cache ⇄ member chain ─▶ align ─▶ … ─▶ measure ─▶ report (ours)
//   input_node        │          (surfdiff::MemberStageNodes)      (surfdiff::PairStageNodes,    │
//                     │                                              gvf/map/refine on device d)  │
//                     └──────────────────────── decrement ◀──────────────────────────────────────┘
//
// Usage: stream_frames [--spacing A] [--device all|auto|0,1|...] [--in-flight N] STRUCTURE...
// Every model of every STRUCTURE (one multi-model PDB, or several files) is a frame; frame 0 is
// the reference. Prints one line per frame as it finishes, then how many pairs each device ran.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <tbb/flow_graph.h>

#include "graph/context_pool.hpp"   // for device_pools, pool_pointers
#include "graph/member_cache.hpp"   // for MemberCache, prepare_members
#include "graph/stage_nodes.hpp"    // for MemberStageNodes, PairStageNodes
#include "nodes/structure.hpp"      // for read_structures
#include "opencl/context.hpp"       // for ocl::Context::device

namespace {

using surfdiff::PairFlow;

struct Args {
  std::string device = "all";
  float spacing = 0;  // 0: PairOptions' default
  std::size_t in_flight = 0;  // 0: two per device slot, plus one
  std::vector<std::string> files;
};

Args parse_args(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--device" && has_value) a.device = argv[++i];
    else if (arg == "--spacing" && has_value) a.spacing = std::stof(argv[++i]);
    else if (arg == "--in-flight" && has_value) a.in_flight = std::stoul(argv[++i]);
    else if (arg.rfind("--", 0) == 0) throw std::invalid_argument("unknown option " + arg);
    else a.files.push_back(arg);
  }
  return a;
}

std::vector<surfdiff::Structure> read_frames(const std::vector<std::string>& files) {
  std::vector<surfdiff::Structure> frames;
  for (const std::string& f : files)
    for (surfdiff::Structure& s : surfdiff::read_structures(f)) frames.push_back(std::move(s));
  if (frames.size() < 2) throw std::invalid_argument("need a reference and at least one frame");
  return frames;
}

// What our report node saw: pairs per device (PairFlow::device) and failures (errors as values).
struct Tally {
  std::vector<std::size_t> per_device;
  std::size_t pairs = 0, failed = 0;
};

void report(const PairFlow& p, const std::vector<std::string>& labels, Tally& tally) {
  ++tally.pairs;
  if (!p.ok()) {
    ++tally.failed;
    std::printf("frame %zu %s: failed: %s\n", p.task.source, labels[p.task.source].c_str(), p.error.c_str());
    return;
  }
  ++tally.per_device.at(std::size_t(p.device));
  const surfdiff::GlobalDescriptors& d = p.result->global;
  char d_phi[32] = "none";  // without a potential (a PDB input has no charges)
  if (d.has_attribute) std::snprintf(d_phi, sizeof d_phi, "%.17g", d.D_phi);
  std::printf("frame %zu %s -> %s  G %.17g  D_phi %s  RMSD %.17g  device %d\n", p.task.source,
              labels[p.task.source].c_str(), labels[p.task.target].c_str(), d.G, d_phi, d.RMSD, p.device);
}

// Builds the graph, runs it to the end (our wait_for_all) and tallies what reached our node.
Tally compare_frames(const std::vector<surfdiff::Structure>& frames, const surfdiff::PairOptions& o,
                     const std::vector<std::unique_ptr<surfdiff::ContextPool>>& devices, std::size_t in_flight) {
  std::vector<std::string> labels;
  for (const surfdiff::Structure& s : frames) labels.push_back(s.label);
  // At most in_flight frames between the limiter and our node; the reference stays resident.
  surfdiff::MemberCache cache(frames.size(), surfdiff::prepare_members(frames, o), in_flight + 1);
  Tally tally;
  tally.per_device.assign(devices.size(), 0);

  tbb::flow::graph g;
  std::size_t next = 1;  // frame 0 is the reference
  tbb::flow::input_node<PairFlow> source(g, [&](tbb::flow_control& fc) {
    PairFlow p;
    if (next >= frames.size()) fc.stop();
    else p.task = {next++, 0};
    return p;
  });
  tbb::flow::limiter_node<PairFlow> limiter(g, in_flight);
  surfdiff::MemberStageNodes members(g, cache, *devices.front());  // members on the first device
  surfdiff::PairStageNodes pairs(g, o, surfdiff::pool_pointers(devices));
  tbb::flow::function_node<PairFlow, tbb::flow::continue_msg> sink(g, tbb::flow::serial, [&](const PairFlow& p) {
    report(p, labels, tally);
    return tbb::flow::continue_msg();
  });
  tbb::flow::make_edge(source, limiter);
  tbb::flow::make_edge(limiter, members.input());
  tbb::flow::make_edge(members.output(), pairs.input());
  tbb::flow::make_edge(pairs.output(), sink);
  tbb::flow::make_edge(sink, limiter.decrementer());
  source.activate();
  g.wait_for_all();
  return tally;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args a = parse_args(argc, argv);
    const std::vector<surfdiff::Structure> frames = read_frames(a.files);
    surfdiff::PairOptions o;
    if (a.spacing > 0) o.density.spacing = a.spacing;
    o.residues = false;  // we print global descriptors only
    o.validate();
    const std::vector<std::unique_ptr<surfdiff::ContextPool>> devices = surfdiff::device_pools(a.device);
    const std::size_t in_flight = a.in_flight ? a.in_flight : 2 * devices.size() + 1;
    const Tally t = compare_frames(frames, o, devices, in_flight);
    std::printf("%zu pairs against %s on %zu devices:", t.pairs, frames[0].label.c_str(), devices.size());
    for (std::size_t d = 0; d < devices.size(); ++d)
      std::printf(" device %zu (%s) %zu pairs;", d, devices[d]->base().device().name.c_str(), t.per_device[d]);
    std::printf(" %zu failed\n", t.failed);
    return t.failed == 0 && t.pairs + 1 == frames.size() ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stream_frames: error: %s\n", e.what());
    return 1;
  }
}
