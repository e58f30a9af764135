// surfdiff plot M.csv -o matrix.png: the matrix plot of a global descriptor over an ensemble (SPEC §11).
#include <cstdio>
#include <filesystem>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "nodes/error.hpp"
#include "render/matrix_csv.hpp"
#include "render/matrix_plot.hpp"
#include "render/option_text.hpp"
#include "render/png_io.hpp"

namespace surfdiff::app {

namespace {

struct PlotArgs {
  std::string input, output = "matrix.png", range;
  render::MatrixPlotOptions plot;
};

int run_plot(PlotArgs& a) {
  using namespace render;
  if (!a.range.empty()) {
    const auto [lo, hi] = parse_range(a.range);
    a.plot.min = lo, a.plot.max = hi;
  }
  if (a.plot.cell < 0 || a.plot.cell > 200) throw InputError("--cell", "must be 0 (auto) to 200 pixels");
  if (a.plot.text_scale < 1 || a.plot.text_scale > 4) throw InputError("--text-scale", "must be 1 to 4");
  if (!(a.plot.symmetric_tolerance >= 0)) throw InputError("--symmetric-tolerance", "must be >= 0");
  create_parent_directory(a.output);  // before the work, so a bad -o fails at once
  const DescriptorMatrix m = read_matrix_csv(a.input);
  const MatrixPlot p = plot_matrix(m, a.plot);
  write_png(a.output, p.image);
  std::printf("wrote %s (%dx%d, %zu members, %s%s, range %.4g..%.4g)\n", a.output.c_str(), p.image.width,
              p.image.height, m.size(), p.symmetric ? "symmetric: lower triangle" : "full matrix",
              a.plot.cluster ? ", average-linkage order" : "", p.min, p.max);
  return 0;
}

}  // namespace

Runner add_plot_command(CLI::App& app) {
  auto a = std::make_shared<PlotArgs>();
  auto* cmd = app.add_subcommand("plot", "Draw an ensemble's descriptor matrix (CSV) as a heatmap PNG");
  cmd->add_option("matrix", a->input, "Matrix CSV: ',label1,label2,...' then 'label_i,v_i1,...' (empty = missing)")
      ->required();
  cmd->add_option("-o,--output", a->output, "PNG file")->capture_default_str();
  cmd->add_flag("--cluster", a->plot.cluster, "Order by average-linkage clustering of (M+M^T)/2 and draw the dendrogram");
  cmd->add_option("--range", a->range, "Colour range LO,HI (default: min(0, smallest) and the largest cell)");
  cmd->add_option("--symmetric-tolerance", a->plot.symmetric_tolerance,
                  "Relative to max|M|: a matrix symmetric within it shows its lower triangle only")
      ->capture_default_str();
  cmd->add_option("--hue", a->plot.hue_degrees, "Hue of the ramp, degrees (0 red)")->capture_default_str();
  cmd->add_option("--cell", a->plot.cell, "Cell size in pixels (0: auto)")->capture_default_str();
  cmd->add_option("--text-scale", a->plot.text_scale, "Text size factor")->capture_default_str();
  cmd->add_option("--title", a->plot.title, "Title (default: descriptor and units)");
  return [a]() { return run_plot(*a); };
}

}  // namespace surfdiff::app
