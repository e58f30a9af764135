// surfdiff view DIR: the interactive viewer (GLFW + Dear ImGui) of a pair or an ensemble (SPEC §11).
#include <cstdio>
#include <filesystem>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "apps/options.hpp"  // for opencl_context
#include "graph/viewer_node.hpp"
#include "nodes/error.hpp"
#include "render/comparative_view.hpp"
#include "render/option_text.hpp"
#include "render/viewer.hpp"

namespace surfdiff::app {

namespace {

struct ViewArgs {
  std::string dir, device = "auto", attribute = "auto", size = "1280x800", direction = "auto", range, unmapped = "auto", open;
  bool no_tubes = false;
  render::ViewerOptions viewer;
};

int run_view(ViewArgs& a) {
  using namespace render;
  ViewerOptions& o = a.viewer;
  const auto [w, h] = parse_size(a.size);
  o.width = w, o.height = h;
  if (a.direction != "auto") o.direction = parse_direction(a.direction);
  if (a.attribute != "auto") {
    o.view.attribute = parse_attribute(a.attribute);
    o.attribute_given = true;
  }
  if (!a.range.empty()) {
    const auto [lo, hi] = parse_range(a.range);
    o.view.colour_min = lo, o.view.colour_max = hi;
  }
  o.view.unmapped = parse_unmapped_style(a.unmapped);
  o.style.show_tubes = !a.no_tubes;
  if (!a.open.empty()) {
    const auto [row, col] = parse_cell(a.open, "--open");
    o.open_row = row, o.open_col = col;
  }
  if (o.frames < 0) throw InputError("--frames", "must be >= 0");
  if (!o.screenshot.empty() && o.frames == 0) throw InputError("--screenshot", "needs --frames N (the frame to save)");
  // A click on a pair not stored under DIR/pairs/ computes it, on a thread of its own, from the
  // ensemble's journal header or summary.json. The OpenCL context and its programs are made here,
  // on the GUI thread: PoCL's first use sets up LLVM, which gives the thread it runs on a signal
  // stack of its own, and a thread that then exits is not where that should happen.
  const std::string dir = a.dir;
  namespace fs = std::filesystem;
  if (fs::exists(fs::path(dir) / "journal.jsonl") || fs::exists(fs::path(dir) / "summary.json")) {
    std::shared_ptr<ocl::Context> ctx = opencl_context(a.device);
    ctx->warm_programs();
    o.compute_pair = [dir, ctx](std::size_t i, std::size_t j) { return compute_ensemble_pair(dir, i, j, ctx.get()); };
  }
  const int rc = run_viewer(a.dir, o);
  if (!o.screenshot.empty()) std::printf("wrote %s\n", o.screenshot.c_str());
  return rc;
}

}  // namespace

Runner add_view_command(CLI::App& app) {
  auto a = std::make_shared<ViewArgs>();
  auto* cmd = app.add_subcommand("view", "Open the interactive viewer on a pair or ensemble directory (needs a display)");
  cmd->add_option("dir", a->dir, "A 'surfdiff pair' output directory, or an ensemble directory with *.csv matrices")
      ->required();
  cmd->add_option("--attribute", a->attribute, "auto | d_phi | d_sign | g | phi_source | phi_target")->capture_default_str();
  cmd->add_option("--size", a->size, "Window size WIDTHxHEIGHT")->capture_default_str();
  cmd->add_option("--view", a->direction,
                  "Initial direction from the centre to the eye, x,y,z (auto: facing the largest differences)")
      ->capture_default_str();
  cmd->add_option("--range", a->range, "Colour range LO,HI (default: 0 and the 99th percentile)");
  cmd->add_option("--unmapped", a->unmapped, "auto | hide | blue | show")->capture_default_str();
  cmd->add_flag("--no-tubes", a->no_tubes, "Start with the backbones hidden");
  cmd->add_option("--open", a->open, "Ensemble: open pair I,J (source row I, target column J, 0-based) as a click would");
  cmd->add_option("--device", a->device, "OpenCL device for pairs computed on demand: auto, cpu, gpu or a number from 'surfdiff devices'")
      ->capture_default_str();
  cmd->add_option("--screenshot", a->viewer.screenshot, "Save the window as PNG after --frames frames, then exit");
  cmd->add_option("--frames", a->viewer.frames, "Exit after this many frames (0: run until closed)")->capture_default_str();
  return [a]() { return run_view(*a); };
}

}  // namespace surfdiff::app
