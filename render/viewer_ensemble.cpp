#include "render/viewer_ensemble.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>

#include <imgui.h>

#include "nodes/descriptor_table.hpp"
#include "render/absent_descriptors.hpp"

namespace surfdiff::render {

namespace fs = std::filesystem;

std::string ensemble_pair_dir(const std::string& dir, std::size_t i, std::size_t j) {
  return (fs::path(dir) / "pairs" / (std::to_string(i) + "_" + std::to_string(j))).string();
}

std::vector<std::string> ensemble_matrix_files(const std::string& dir) {
  // The descriptor matrices in the table's order, each with its symmetrised copy; other CSV
  // files (a pair's residues.csv, the residue tables) are not matrices of members.
  std::vector<std::string> files;
  std::error_code ec;
  for (const DescriptorEntry& d : descriptor_table()) {
    if (!d.matrix) continue;
    for (const char* suffix : {"", "_sym"}) {
      const fs::path f = fs::path(dir) / (std::string(d.name) + suffix + ".csv");
      if (fs::is_regular_file(f, ec)) files.push_back(f.string());
    }
  }
  return files;
}

EnsembleBrowser::EnsembleBrowser(const GlApi& gl, const std::string& dir, const MatrixPlotOptions& options,
                                 std::shared_ptr<LiveMatrix> live, ComputePair compute)
    : gl_(gl), dir_(dir), options_(options), live_(std::move(live)), compute_(std::move(compute)) {
  if (live_) {
    live_version_ = live_->version();
    for (DescriptorMatrix& m : live_->snapshot()) {
      names_.push_back(m.name);
      matrices_.emplace_back(std::move(m));
      errors_.emplace_back();
    }
  } else {
    for (const std::string& f : ensemble_matrix_files(dir)) {
      names_.push_back(fs::path(f).filename().string());
      try {
        matrices_.emplace_back(read_matrix_csv(f));
        errors_.emplace_back();
      } catch (const std::exception& e) {
        matrices_.emplace_back();
        errors_.emplace_back(e.what());
      }
    }
  }
  gl_.GenTextures(1, &texture_);
  absent_ = absent_descriptors(matrices_);
  if (!names_.empty()) select(int(initial_matrix(names_, absent_)));
}

void EnsembleBrowser::refresh_live() {
  if (!live_ || live_->version() == live_version_) return;
  live_version_ = live_->version();
  std::vector<DescriptorMatrix> all = live_->snapshot();
  for (std::size_t k = 0; k < all.size(); ++k) {
    matrices_[k] = std::move(all[k]);
    errors_[k].clear();
  }
  absent_ = absent_descriptors(matrices_);
  select(user_chose_ ? current_ : int(initial_matrix(names_, absent_)));
}

EnsembleBrowser::~EnsembleBrowser() { gl_.DeleteTextures(1, &texture_); }

void EnsembleBrowser::select(int index) {
  current_ = index;
  plot_.reset();
  const auto& m = matrices_[std::size_t(index)];
  if (!m) return;
  try {
    MatrixPlotOptions o = options_;
    if (absent_[std::size_t(index)]) o.absent_text = kAbsentText, o.cluster = false;  // nothing to cluster on
    plot_ = plot_matrix(*m, o);
  } catch (const std::exception& e) {
    errors_[std::size_t(index)] = e.what();
    return;
  }
  gl_.BindTexture(GL_TEXTURE_2D, texture_);
  gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, plot_->image.width, plot_->image.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 plot_->image.pixels.data());
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

std::size_t EnsembleBrowser::members() const {
  return current_ >= 0 && matrices_[std::size_t(current_)] ? matrices_[std::size_t(current_)]->size() : 0;
}

std::optional<std::string> EnsembleBrowser::pick(std::size_t i, std::size_t j) {
  if (i >= members() || j >= members()) {
    status_ = "no cell " + std::to_string(i) + "," + std::to_string(j) + " in a " + std::to_string(members()) +
              "-member matrix";
    return std::nullopt;
  }
  const DescriptorMatrix& m = *matrices_[std::size_t(current_)];
  const std::string pair = ensemble_pair_dir(dir_, i, j);
  if (fs::exists(fs::path(pair) / "result.json")) {
    status_ = "opened " + m.labels[i] + " -> " + m.labels[j] + " (" + pair + ")";
    return pair;
  }
  if (compute_ && computing()) {
    status_ = "still computing " + pending_pair_ + " (one pair at a time)";
    return std::nullopt;
  }
  if (compute_) {
    pending_pair_ = m.labels[i] + " -> " + m.labels[j];
    pending_ = std::async(std::launch::async, compute_, i, j);  // the GUI thread draws on meanwhile
    status_ = "computing " + pending_pair_ + " ...";
    return std::nullopt;
  }
  status_ = m.labels[i] + " -> " + m.labels[j] + " is not computed yet (" + pair + " does not exist)";
  return std::nullopt;
}

std::optional<std::string> EnsembleBrowser::poll() {
  if (!computing() || pending_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return std::nullopt;
  try {
    const std::string computed = pending_.get();
    status_ = "computed " + pending_pair_ + " (" + computed + ")";
    return computed;
  } catch (const std::exception& e) {
    status_ = "cannot compute " + pending_pair_ + ": " + e.what();
    return std::nullopt;
  }
}

std::optional<std::string> EnsembleBrowser::wait() {
  if (computing()) pending_.wait();
  return poll();
}

std::optional<std::string> EnsembleBrowser::draw_window() {
  std::optional<std::string> open = poll();
  refresh_live();
  if (names_.empty()) return open;
  ImGui::SetNextWindowPos(ImVec2(10, 420), ImGuiCond_FirstUseEver);  // below the controls
  ImGui::Begin("Ensemble matrix");
  if (live_) {
    const std::size_t n = live_->size();
    ImGui::Text("%s: %zu of %zu cells", live_->finished() ? "finished" : "running", live_->filled(), n * n);
    const std::string s = live_->status();
    if (!s.empty()) ImGui::TextWrapped("%s", s.c_str());
  }
  if (ImGui::BeginCombo("matrix", names_[std::size_t(current_)].c_str())) {
    for (int k = 0; k < int(names_.size()); ++k)
      if (ImGui::Selectable(names_[std::size_t(k)].c_str(), k == current_)) user_chose_ = true, select(k);
    ImGui::EndCombo();
  }
  bool changed = ImGui::Checkbox("cluster (average linkage)", &options_.cluster);
  if (changed) select(current_);
  const std::string& error = errors_[std::size_t(current_)];
  if (!error.empty()) ImGui::TextWrapped("%s", error.c_str());
  if (plot_) {
    const ImVec2 size(float(plot_->image.width), float(plot_->image.height));
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<std::uintptr_t>(texture_)), size);
    const ImVec2 origin = ImGui::GetItemRectMin();
    const ImVec2 mouse = ImGui::GetMousePos();
    std::size_t i = 0, j = 0;
    const bool over = ImGui::IsItemHovered() &&
                      plot_->layout.cell_at(int(mouse.x - origin.x), int(mouse.y - origin.y), &i, &j);
    const DescriptorMatrix& m = *matrices_[std::size_t(current_)];
    if (over) {
      ImGui::BeginTooltip();
      ImGui::Text("%s -> %s: %.4g", m.labels[i].c_str(), m.labels[j].c_str(), m.at(i, j));
      ImGui::EndTooltip();
    }
    if (over && ImGui::IsItemClicked())
      if (auto picked = pick(i, j)) open = picked;
  }
  if (!status_.empty()) ImGui::TextWrapped("%s", status_.c_str());
  ImGui::End();
  return open;
}

}  // namespace surfdiff::render
