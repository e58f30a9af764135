// Off-screen OpenGL through OSMesa: rendering with no display, read back as an Image.
#pragma once

// Off-screen OpenGL through OSMesa (llvmpipe): a 3.3 core context with no display, drawing into
// a multisampled framebuffer that is resolved and read back as an Image. For CI and `render`.

#include <memory>

#include "render/gl_api.hpp"  // for GlApi
#include "render/image.hpp"   // for Image

namespace surfdiff::render {

class Framebuffer;

class OffscreenContext {
public:
  // width × height pixels (1 to 8192 each), `samples` MSAA samples (0 or 1: none; clamped to the
  // driver's maximum). Throws std::runtime_error when OSMesa cannot create the context.
  OffscreenContext(int width, int height, int samples = 4);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  const GlApi& gl() const { return gl_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int samples() const { return samples_; }
  // Makes this context current and its framebuffer the draw target.
  void bind();
  // Resolves the samples and returns the picture, top row first, alpha 255.
  Image read();

private:
  void create_framebuffers(int samples);
  void release() noexcept;  // deletes the framebuffers and the context; safe to call twice
  struct State;
  std::unique_ptr<State> state_;
  GlApi gl_;
  int width_ = 0, height_ = 0, samples_ = 0;
};

// Reads [0, width) × [0, height) of the bound read framebuffer, top row first, alpha 255.
Image read_pixels(const GlApi& gl, int width, int height);

}  // namespace surfdiff::render
