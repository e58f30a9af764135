// The viewer's ensemble window: matrix plots whose cells open computed pairs.
#pragma once

// The ensemble part of the viewer: the matrix plots of an ensemble directory (DIR/*.csv), or of a
// live matrix filling while the ensemble runs, in a window where clicking a cell opens that
// pair's 3D view from DIR/pairs/<i>_<j>/, computing it first through a callback when it is not
// stored. The callback runs on a thread of its own, one pair at a time, while the window keeps
// drawing; draw_window() polls it every frame and opens the pair once it is there.

#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "render/gl_api.hpp"       // for GlApi
#include "render/live_matrix.hpp"  // for LiveMatrix
#include "render/matrix_csv.hpp"   // for DescriptorMatrix
#include "render/matrix_plot.hpp"  // for MatrixPlot, MatrixPlotOptions

namespace surfdiff::render {

// The directory of the pair (source i, target j), 0-based member indices in the CSV's order:
// DIR/pairs/<i>_<j>.
std::string ensemble_pair_dir(const std::string& dir, std::size_t i, std::size_t j);

// The descriptor matrices of dir (nodes/descriptor_table.hpp, each then its _sym copy), in the
// table's order; other CSV files are not listed. Empty when there are none.
std::vector<std::string> ensemble_matrix_files(const std::string& dir);

// Computes the pair (source i, target j) and returns its directory; throws on failure.
using ComputePair = std::function<std::string(std::size_t, std::size_t)>;

class EnsembleBrowser {
public:
  // Reads every matrix of dir (a file that fails to read is listed with its error), or, with
  // live set, shows live's matrices (re-read whenever its version changes). compute: what a
  // click on a pair without DIR/pairs/<i>_<j>/result.json calls (unset: nothing is computed).
  EnsembleBrowser(const GlApi& gl, const std::string& dir, const MatrixPlotOptions& options,
                  std::shared_ptr<LiveMatrix> live = nullptr, ComputePair compute = nullptr);
  ~EnsembleBrowser();
  EnsembleBrowser(const EnsembleBrowser&) = delete;
  EnsembleBrowser& operator=(const EnsembleBrowser&) = delete;

  bool empty() const { return names_.empty(); }
  std::size_t members() const;  // of the matrix shown (0 when none could be read)
  // What a click on cell (source i, target j) does: the pair directory when it holds a computed
  // pair; else, with a compute callback, starts computing it on a thread of its own and returns
  // nothing (poll() or wait() gives the directory when it is done; a click while a pair is being
  // computed starts nothing); status() says which.
  std::optional<std::string> pick(std::size_t i, std::size_t j);
  bool computing() const { return pending_.valid(); }
  // The pair being computed, once its callback has returned (without waiting): its directory,
  // or nothing when it failed (status() says why) or is not done yet.
  std::optional<std::string> poll();
  // The same, waiting for the callback (--open at start-up, which prints the outcome).
  std::optional<std::string> wait();
  const std::string& status() const { return status_; }
  // Draws the ImGui window; returns the pair directory to open when a cell with a computed
  // pair was clicked or the pair computed for a click is done.
  std::optional<std::string> draw_window();

private:
  void select(int index);
  void refresh_live();  // new snapshot when the live matrix changed

  const GlApi& gl_;
  std::string dir_;
  MatrixPlotOptions options_;
  std::shared_ptr<LiveMatrix> live_;
  ComputePair compute_;
  std::uint64_t live_version_ = 0;
  std::vector<std::string> names_, errors_;  // per matrix: the name shown, the read/plot error
  std::vector<std::optional<DescriptorMatrix>> matrices_;
  std::vector<bool> absent_;  // per matrix: cannot have values in this run (absent_descriptors)
  bool user_chose_ = false;   // a matrix picked in the combo box stays shown
  int current_ = -1;
  std::optional<MatrixPlot> plot_;
  unsigned texture_ = 0;
  std::string status_;
  std::string pending_pair_;          // "A -> B", for the status line
  std::future<std::string> pending_;  // the pair being computed (declared last: destroyed first, waiting for it)
};

}  // namespace surfdiff::render
