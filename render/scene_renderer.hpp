// Draws a comparative view with OpenGL 3.3 core, transparent triangles sorted back to front.
#pragma once

// Draws a comparative view with OpenGL 3.3 core through a GlApi table: opaque tubes and
// triangles first, then the transparent triangles sorted back to front every frame, then a 2D
// overlay (caption, colour bar). Used by the off-screen renderer and by the viewer window.

#include <cstdint>
#include <vector>

#include "render/camera.hpp"            // for Camera
#include "render/colour_ramp.hpp"       // for Colour
#include "render/comparative_view.hpp"  // for ComparativeView, ColouredMesh
#include "render/gl_api.hpp"            // for GlApi
#include "render/image.hpp"             // for Image

namespace surfdiff::render {

struct SceneStyle {
  Colour background{0.11f, 0.12f, 0.14f, 1};
  // Blinn-Phong with a light from the upper right, front: colour·(ambient + diffuse·cos) +
  // specular·cos_h^shininess. specular = 0 keeps every pixel's hue and saturation those of its
  // colour ramp (shading then only scales the HSV value).
  float ambient = 0.35f, diffuse = 0.65f, specular = 0.2f, shininess = 40;
  bool show_surface = true, show_tubes = true, show_overlay = true;
};

// Triangles of m whose three vertices have α ≥ 1 (opaque) come first; the rest follow sorted
// back to front by their centroid's depth in `view` (ties by index: deterministic). Returns the
// index list and sets *opaque_count.
std::vector<std::uint32_t> depth_sorted_indices(const ColouredMesh& m, const Mat4& view, std::size_t* opaque_count);

class SceneRenderer {
public:
  // Compiles the shaders; needs a current OpenGL 3.3 core context. Throws std::runtime_error
  // with the compiler log on failure.
  explicit SceneRenderer(const GlApi& gl);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  void set_view(const ComparativeView& view);
  void set_overlay(const Image& overlay);  // top row first; an empty image removes it
  // Draws into the bound framebuffer's [0, width) × [0, height) viewport.
  void draw(const Camera& camera, int width, int height, const SceneStyle& style);

private:
  struct MeshBuffers {
    unsigned vao = 0, vbo = 0, ibo = 0;
    std::size_t triangles = 0;
  };
  void upload(MeshBuffers& b, const ColouredMesh& m);
  void release(MeshBuffers& b);

  const GlApi& gl_;
  unsigned mesh_program_ = 0, overlay_program_ = 0, overlay_vao_ = 0, overlay_texture_ = 0;
  bool has_overlay_ = false;
  MeshBuffers surface_, tubes_;
  ColouredMesh surface_mesh_;  // kept for the per-frame depth sort
};

}  // namespace surfdiff::render
