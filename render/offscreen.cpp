#include "render/offscreen.hpp"

#include <GL/osmesa.h>
#include <dlfcn.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace surfdiff::render {

namespace {

// OSMesa's four entry points, from the library loaded on the first off-screen context and kept
// (RTLD_LOCAL: its gl* exports stay out of the process's global scope). Linked, it would be
// loaded by every surfdiff run, rendering or not, with LLVM behind it: about 50 ms of start-up.
struct OsMesa {
  decltype(&OSMesaCreateContextAttribs) CreateContextAttribs = nullptr;
  decltype(&OSMesaMakeCurrent) MakeCurrent = nullptr;
  decltype(&OSMesaDestroyContext) DestroyContext = nullptr;
  decltype(&OSMesaGetProcAddress) GetProcAddress = nullptr;
};

template <class F>
void bind_symbol(void* lib, const char* name, F& f) {
  f = reinterpret_cast<F>(dlsym(lib, name));
  if (!f) throw std::runtime_error(std::string(SURFDIFF_OSMESA_LIBRARY " has no ") + name);
}

const OsMesa& osmesa() {
  static const OsMesa api = [] {
    void* lib = dlopen(SURFDIFF_OSMESA_LIBRARY, RTLD_NOW | RTLD_LOCAL);
    if (!lib)
      throw std::runtime_error(std::string("cannot load " SURFDIFF_OSMESA_LIBRARY " (Debian: libosmesa6): ") +
                               dlerror());
    OsMesa a;
    bind_symbol(lib, "OSMesaCreateContextAttribs", a.CreateContextAttribs);
    bind_symbol(lib, "OSMesaMakeCurrent", a.MakeCurrent);
    bind_symbol(lib, "OSMesaDestroyContext", a.DestroyContext);
    bind_symbol(lib, "OSMesaGetProcAddress", a.GetProcAddress);
    return a;
  }();
  return api;
}

GlProc osmesa_proc(const char* name) { return reinterpret_cast<GlProc>(osmesa().GetProcAddress(name)); }

}  // namespace

struct OffscreenContext::State {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;  // OSMesa's own colour buffer (we draw into FBOs)
  GLuint fbo = 0, colour = 0, depth = 0;            // drawn into (multisampled when samples > 1)
  GLuint resolve_fbo = 0, resolve_colour = 0;       // single-sample copy that is read back
};

OffscreenContext::OffscreenContext(int width, int height, int samples)
    : state_(std::make_unique<State>()), width_(width), height_(height) {
  if (width < 1 || height < 1 || width > 8192 || height > 8192)
    throw std::runtime_error("off-screen image size " + std::to_string(width) + "x" + std::to_string(height) +
                             " is outside 1..8192");
  const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                            OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                            OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  state_->context = osmesa().CreateContextAttribs(attributes, nullptr);
  if (!state_->context)
    throw std::runtime_error("OSMesa could not create an OpenGL 3.3 core context (is libosmesa6 from Mesa ≥ 20 installed?)");
  state_->buffer.assign(std::size_t(width) * std::size_t(height) * 4, 0);
  if (!osmesa().MakeCurrent(state_->context, state_->buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
    osmesa().DestroyContext(state_->context);
    throw std::runtime_error("OSMesaMakeCurrent failed");
  }
  try {
    create_framebuffers(samples);
  } catch (...) {
    release();
    throw;
  }
}

void OffscreenContext::create_framebuffers(int samples) {
  const int width = width_, height = height_;
  gl_ = GlApi::load(osmesa_proc);

  GLint max_samples = 0;
  gl_.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples_ = samples > 1 ? std::min(samples, int(max_samples)) : 0;
  State& s = *state_;
  gl_.GenFramebuffers(1, &s.fbo);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, s.fbo);
  gl_.GenRenderbuffers(1, &s.colour);
  gl_.BindRenderbuffer(GL_RENDERBUFFER, s.colour);
  gl_.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, width, height);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, s.colour);
  gl_.GenRenderbuffers(1, &s.depth);
  gl_.BindRenderbuffer(GL_RENDERBUFFER, s.depth);
  gl_.RenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_DEPTH_COMPONENT24, width, height);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, s.depth);
  if (gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("off-screen framebuffer is incomplete");
  gl_.GenFramebuffers(1, &s.resolve_fbo);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, s.resolve_fbo);
  gl_.GenRenderbuffers(1, &s.resolve_colour);
  gl_.BindRenderbuffer(GL_RENDERBUFFER, s.resolve_colour);
  gl_.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_RGBA8, width, height);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, s.resolve_colour);
  if (gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("off-screen resolve framebuffer is incomplete");
  gl_.check("off-screen framebuffer");
  bind();
}

OffscreenContext::~OffscreenContext() { release(); }

void OffscreenContext::release() noexcept {
  if (!state_ || !state_->context) return;
  State& s = *state_;
  osmesa().MakeCurrent(s.context, s.buffer.data(), GL_UNSIGNED_BYTE, width_, height_);
  if (gl_.DeleteFramebuffers) {
    gl_.DeleteFramebuffers(1, &s.fbo);
    gl_.DeleteFramebuffers(1, &s.resolve_fbo);
    gl_.DeleteRenderbuffers(1, &s.colour);
    gl_.DeleteRenderbuffers(1, &s.depth);
    gl_.DeleteRenderbuffers(1, &s.resolve_colour);
  }
  osmesa().MakeCurrent(nullptr, nullptr, 0, 0, 0);  // no destroyed context stays current here
  osmesa().DestroyContext(s.context);
  s.context = nullptr;
}

void OffscreenContext::bind() {
  osmesa().MakeCurrent(state_->context, state_->buffer.data(), GL_UNSIGNED_BYTE, width_, height_);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, state_->fbo);
  gl_.Viewport(0, 0, width_, height_);
}

Image OffscreenContext::read() {
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, state_->fbo);
  gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, state_->resolve_fbo);
  gl_.BlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, state_->resolve_fbo);
  Image image = read_pixels(gl_, width_, height_);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, state_->fbo);
  gl_.check("off-screen read back");
  return image;
}

Image read_pixels(const GlApi& gl, int width, int height) {
  Image image(width, height);
  std::vector<unsigned char> rows(image.pixels.size());
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
  const std::size_t stride = std::size_t(width) * 4;
  for (int y = 0; y < height; ++y)  // GL's first row is the bottom one
    std::memcpy(&image.pixels[std::size_t(y) * stride], &rows[std::size_t(height - 1 - y) * stride], stride);
  for (std::size_t i = 3; i < image.pixels.size(); i += 4) image.pixels[i] = 255;
  return image;
}

}  // namespace surfdiff::render
