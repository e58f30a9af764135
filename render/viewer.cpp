#include "render/viewer.hpp"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>

#include "nodes/error.hpp"
#include "render/offscreen.hpp"  // for read_pixels
#include "render/pair_scene.hpp"
#include "render/png_io.hpp"
#include "render/snapshot.hpp"  // for frame_view
#include "render/viewer_ensemble.hpp"

namespace surfdiff::render {

namespace fs = std::filesystem;

namespace {

GlProc glfw_proc(const char* name) { return reinterpret_cast<GlProc>(glfwGetProcAddress(name)); }

void glfw_error(int code, const char* text) { std::fprintf(stderr, "surfdiff view: GLFW error %d: %s\n", code, text); }

// Everything that belongs to the pair on screen.
struct PairState {
  PairScene scene;
  ComparativeView view;
  Camera camera;
};

class Viewer {
public:
  Viewer(GLFWwindow* window, const std::string& dir, const ViewerOptions& options)
      : window_(window), options_(options), gl_(GlApi::load(glfw_proc)), renderer_(gl_) {
    if (fs::exists(fs::path(dir) / "result.json")) open_pair(dir);
    ensemble_ = std::make_unique<EnsembleBrowser>(gl_, dir, options.plot, options.live, options.compute_pair);
    if (options.open_row >= 0 && options.open_col >= 0) {
      // At start-up the pair is awaited (its outcome is printed); a click later is not.
      auto pair = ensemble_->pick(std::size_t(options.open_row), std::size_t(options.open_col));
      if (!pair && ensemble_->computing()) pair = ensemble_->wait();
      if (pair) open_pair(*pair);
      std::printf("%s\n", ensemble_->status().c_str());
    }
  }

  void open_pair(const std::string& dir) {
    try {
      auto state = std::make_unique<PairState>();
      state->scene = load_pair_scene(dir);
      if (!options_.attribute_given || !state->scene.attribute(to_string(options_.view.attribute)))
        options_.view.attribute = default_attribute(state->scene);
      state->view = build_comparative_view(state->scene, options_.view);
      pair_ = std::move(state);
      renderer_.set_view(pair_->view);
      reset_camera();
      overlay_size_[0] = overlay_size_[1] = -1;
      message_.clear();
      for (const std::string& w : pair_->scene.warnings) message_ += w + "\n";
    } catch (const std::exception& e) {
      message_ = e.what();
    }
  }

  void reset_camera() {
    int w = 1, h = 1;
    glfwGetFramebufferSize(window_, &w, &h);
    // Right of the control panel (placed at x = 10, 360 wide), where the window leaves room.
    pair_->camera = frame_view(pair_->view, w, std::max(h, 1), options_.direction.value_or(pair_->view.focus.direction),
                               options_.style.show_overlay, {}, 370);
  }

  void rebuild() {
    try {
      pair_->view = build_comparative_view(pair_->scene, options_.view);
      renderer_.set_view(pair_->view);
      overlay_size_[0] = -1;
      message_.clear();
    } catch (const std::exception& e) {
      message_ = e.what();
    }
  }

  void handle_mouse() {
    const ImGuiIO& io = ImGui::GetIO();
    if (!pair_ || io.WantCaptureMouse) return;
    Camera& c = pair_->camera;
    const float dx = io.MouseDelta.x, dy = io.MouseDelta.y;
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left) && !io.KeyShift) c.orbit(-0.008f * dx, -0.008f * dy);
    if (ImGui::IsMouseDown(ImGuiMouseButton_Right) || ImGui::IsMouseDown(ImGuiMouseButton_Middle) ||
        (ImGui::IsMouseDown(ImGuiMouseButton_Left) && io.KeyShift)) {
      const float scale = c.distance * 0.0015f;
      c.pan(-dx * scale, dy * scale);
    }
    if (io.MouseWheel != 0) c.zoom(std::pow(0.9f, io.MouseWheel));
  }

  void draw_controls() {
    ImGui::SetNextWindowPos(ImVec2(10, 40), ImGuiCond_FirstUseEver);  // below the caption
    ImGui::SetNextWindowSize(ImVec2(360, 0), ImGuiCond_FirstUseEver);
    ImGui::Begin("surfdiff");
    if (pair_) {
      const PairScene& s = pair_->scene;
      ImGui::Text("%s -> %s", s.source_label.c_str(), s.target_label.c_str());
      bool dirty = false;
      const Attribute all[] = {Attribute::DPhi, Attribute::DSign, Attribute::G, Attribute::PhiSource, Attribute::PhiTarget};
      if (ImGui::BeginCombo("attribute", to_string(options_.view.attribute))) {
        for (Attribute a : all)
          if (s.attribute(to_string(a)) && ImGui::Selectable(to_string(a), a == options_.view.attribute)) {
            options_.view.attribute = a;
            options_.view.colour_min.reset();
            options_.view.colour_max.reset();
            dirty = true;
          }
        ImGui::EndCombo();
      }
      ComparativeViewOptions& v = options_.view;
      if (is_potential(v.attribute)) {
        dirty |= ImGui::SliderFloat("limit [kT/e]", &v.potential_limit, 0.1f, 30.0f, "%.2f");
      } else {
        float lo = pair_->view.scale.saturation.min, hi = pair_->view.scale.saturation.max;
        if (ImGui::DragFloatRange2("colour range", &lo, &hi, 0.01f * std::max(1e-3f, hi - lo), 0.0f, 0.0f, "%.3f")) {
          if (hi > lo) v.colour_min = lo, v.colour_max = hi, dirty = true;
        }
        if (ImGui::Button("auto range")) v.colour_min.reset(), v.colour_max.reset(), dirty = true;
      }
      dirty |= ImGui::Checkbox("opacity from g", &v.opacity_from_g);
      dirty |= ImGui::SliderFloat("g_max [A]", &v.g_max, std::max(0.05f, v.g_opaque + 0.05f), 15.0f, "%.2f");
      dirty |= ImGui::SliderFloat("g_opaque [A]", &v.g_opaque, 0.0f, std::max(0.0f, v.g_max - 0.05f), "%.2f");
      dirty |= ImGui::SliderFloat("alpha_min", &v.alpha_min, 0.0f, 1.0f, "%.2f");
      int style = int(v.unmapped);
      const char* styles[] = {"auto", "hidden", "flat blue", "shown"};
      if (ImGui::Combo("unmapped", &style, styles, 4)) v.unmapped = UnmappedStyle(style), dirty = true;
      ImGui::Checkbox("surface", &options_.style.show_surface);
      ImGui::Checkbox("tubes (backbones)", &options_.style.show_tubes);
      ImGui::Checkbox("colour bar", &options_.style.show_overlay);
      ImGui::SliderFloat("specular", &options_.style.specular, 0.0f, 1.0f, "%.2f");
      if (ImGui::Button("reset view")) reset_camera();
      ImGui::Text("%zu unmapped triangles hidden", pair_->view.hidden_triangles);
      ImGui::TextDisabled("left drag: orbit, right drag: pan, wheel: zoom");
      if (dirty) rebuild();
    } else {
      ImGui::TextWrapped("No pair open: click a cell of the ensemble matrix.");
    }
    if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());
    ImGui::End();
  }

  void frame() {
    int w = 1, h = 1;
    glfwGetFramebufferSize(window_, &w, &h);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    handle_mouse();
    draw_controls();
    if (auto pair = ensemble_->draw_window()) open_pair(*pair);
    ImGui::Render();

    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    if (pair_) {
      if (overlay_size_[0] != w || overlay_size_[1] != h) {
        renderer_.set_overlay(view_overlay(w, h, pair_->view));
        overlay_size_[0] = w, overlay_size_[1] = h;
      }
      renderer_.draw(pair_->camera, w, h, options_.style);
    } else {
      const Colour& b = options_.style.background;
      gl_.Viewport(0, 0, w, h);
      gl_.ClearColor(b.r, b.g, b.b, 1);
      gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    }
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }

  // Reads the finished frame from the back buffer (before the swap).
  Image screenshot() {
    int w = 1, h = 1;
    glfwGetFramebufferSize(window_, &w, &h);
    gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    gl_.ReadBuffer(GL_BACK);
    return read_pixels(gl_, w, h);
  }

private:
  GLFWwindow* window_;
  ViewerOptions options_;
  GlApi gl_;
  SceneRenderer renderer_;
  std::unique_ptr<PairState> pair_;
  std::unique_ptr<EnsembleBrowser> ensemble_;
  int overlay_size_[2] = {-1, -1};
  std::string message_;
};

}  // namespace

int run_viewer(const std::string& dir, const ViewerOptions& options, bool* closed_by_user) {
  if (closed_by_user) *closed_by_user = false;
  if (!options.live && !fs::is_directory(dir)) throw InputError(dir, "not a directory");
  if (!options.live && !fs::exists(fs::path(dir) / "result.json") && ensemble_matrix_files(dir).empty())
    throw InputError(dir, "holds neither a pair (result.json) nor an ensemble matrix (*.csv)");
  if (options.width < 64 || options.height < 64) throw InputError("--size", "the window must be at least 64x64");
  options.view.validate();

  glfwSetErrorCallback(glfw_error);
  if (!glfwInit())
    throw std::runtime_error("cannot open a window (no display?): run under 'xvfb-run -a' or set DISPLAY");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, 4);
  GLFWwindow* window = glfwCreateWindow(options.width, options.height, ("surfdiff view " + dir).c_str(), nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    throw std::runtime_error("cannot create an OpenGL 3.3 core window");
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(options.frames > 0 ? 0 : 1);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left behind
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  int status = 0;
  try {
    Viewer viewer(window, dir, options);
    for (int frame = 1; !glfwWindowShouldClose(window); ++frame) {
      glfwPollEvents();
      viewer.frame();
      if (options.frames > 0 && frame >= options.frames) {
        if (!options.screenshot.empty()) write_png(options.screenshot, viewer.screenshot());
        break;
      }
      glfwSwapBuffers(window);
    }
    if (closed_by_user) *closed_by_user = glfwWindowShouldClose(window);
  } catch (...) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
    throw;
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}

}  // namespace surfdiff::render
