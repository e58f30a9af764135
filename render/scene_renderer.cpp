#include "render/scene_renderer.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace surfdiff::render {

namespace {

const char* kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 colour;
uniform mat4 view_matrix;
uniform mat4 projection_matrix;
out vec3 eye_normal;
out vec3 eye_position;
out vec4 base_colour;
void main() {
  vec4 e = view_matrix * vec4(position, 1.0);
  eye_position = e.xyz;
  eye_normal = mat3(view_matrix) * normal;
  base_colour = colour;
  gl_Position = projection_matrix * e;
}
)";

const char* kMeshFragment = R"(#version 330 core
in vec3 eye_normal;
in vec3 eye_position;
in vec4 base_colour;
uniform float ambient;
uniform float diffuse;
uniform float specular;
uniform float shininess;
out vec4 frag_colour;
void main() {
  vec3 n = normalize(eye_normal);
  if (!gl_FrontFacing) n = -n;  // back faces seen through transparent parts
  vec3 l = normalize(vec3(0.35, 0.45, 1.0));
  vec3 v = normalize(-eye_position);
  float d = max(dot(n, l), 0.0);
  float s = d > 0.0 ? pow(max(dot(n, normalize(l + v)), 0.0), shininess) : 0.0;
  frag_colour = vec4(base_colour.rgb * (ambient + diffuse * d) + vec3(specular * s), base_colour.a);
}
)";

// A full-viewport quad from gl_VertexID (no vertex buffer); the texture's first row is the top.
const char* kOverlayVertex = R"(#version 330 core
out vec2 uv;
void main() {
  vec2 p = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
  uv = vec2(p.x, 1.0 - p.y);
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

const char* kOverlayFragment = R"(#version 330 core
in vec2 uv;
uniform sampler2D overlay;
out vec4 frag_colour;
void main() { frag_colour = texture(overlay, uv); }
)";

unsigned compile(const GlApi& gl, GLenum type, const char* source) {
  const GLuint s = gl.CreateShader(type);
  gl.ShaderSource(s, 1, &source, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
    gl.DeleteShader(s);
    throw std::runtime_error(std::string("OpenGL shader compilation failed: ") + log);
  }
  return s;
}

unsigned link(const GlApi& gl, const char* vertex, const char* fragment) {
  const unsigned vs = compile(gl, GL_VERTEX_SHADER, vertex), fs = compile(gl, GL_FRAGMENT_SHADER, fragment);
  const GLuint p = gl.CreateProgram();
  gl.AttachShader(p, vs);
  gl.AttachShader(p, fs);
  gl.LinkProgram(p);
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  GLint ok = 0;
  gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
    gl.DeleteProgram(p);
    throw std::runtime_error(std::string("OpenGL program link failed: ") + log);
  }
  return p;
}

}  // namespace

std::vector<std::uint32_t> depth_sorted_indices(const ColouredMesh& m, const Mat4& view, std::size_t* opaque_count) {
  std::vector<std::uint32_t> indices;
  indices.reserve(m.triangles.size() * 3);
  std::vector<std::pair<float, std::uint32_t>> transparent;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Triangle& tri = m.triangles[t];
    if (m.colours[tri[0]].a >= 1 && m.colours[tri[1]].a >= 1 && m.colours[tri[2]].a >= 1) {
      indices.insert(indices.end(), tri.begin(), tri.end());
    } else {
      const Vec3 c = (m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) / 3.0f;
      // Eye-space z is negative in front of the eye: the most negative is the farthest.
      const float z = view(2, 0) * c.x + view(2, 1) * c.y + view(2, 2) * c.z + view(2, 3);
      transparent.emplace_back(z, std::uint32_t(t));
    }
  }
  if (opaque_count) *opaque_count = indices.size() / 3;
  std::sort(transparent.begin(), transparent.end());
  for (const auto& [z, t] : transparent) {
    (void)z;
    indices.insert(indices.end(), m.triangles[t].begin(), m.triangles[t].end());
  }
  return indices;
}

SceneRenderer::SceneRenderer(const GlApi& gl) : gl_(gl) {
  mesh_program_ = link(gl_, kMeshVertex, kMeshFragment);
  overlay_program_ = link(gl_, kOverlayVertex, kOverlayFragment);
  gl_.GenVertexArrays(1, &overlay_vao_);
  gl_.GenTextures(1, &overlay_texture_);
  gl_.check("SceneRenderer setup");
}

SceneRenderer::~SceneRenderer() {
  release(surface_);
  release(tubes_);
  gl_.DeleteTextures(1, &overlay_texture_);
  gl_.DeleteVertexArrays(1, &overlay_vao_);
  gl_.DeleteProgram(mesh_program_);
  gl_.DeleteProgram(overlay_program_);
}

void SceneRenderer::release(MeshBuffers& b) {
  if (b.vao) gl_.DeleteVertexArrays(1, &b.vao);
  if (b.vbo) gl_.DeleteBuffers(1, &b.vbo);
  if (b.ibo) gl_.DeleteBuffers(1, &b.ibo);
  b = {};
}

void SceneRenderer::upload(MeshBuffers& b, const ColouredMesh& m) {
  release(b);
  b.triangles = m.triangles.size();
  if (b.triangles == 0) return;
  std::vector<float> interleaved;
  interleaved.reserve(m.positions.size() * 10);
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const Vec3& p = m.positions[v];
    const Vec3 n = v < m.normals.size() ? m.normals[v] : Vec3{0, 0, 1};
    const Colour& c = m.colours[v];
    interleaved.insert(interleaved.end(), {p.x, p.y, p.z, n.x, n.y, n.z, c.r, c.g, c.b, c.a});
  }
  std::vector<std::uint32_t> indices;
  for (const Triangle& t : m.triangles) indices.insert(indices.end(), t.begin(), t.end());
  gl_.GenVertexArrays(1, &b.vao);
  gl_.BindVertexArray(b.vao);
  gl_.GenBuffers(1, &b.vbo);
  gl_.BindBuffer(GL_ARRAY_BUFFER, b.vbo);
  gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(interleaved.size() * sizeof(float)), interleaved.data(), GL_STATIC_DRAW);
  const GLsizei stride = 10 * sizeof(float);
  gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(0));
  gl_.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
  gl_.VertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(6 * sizeof(float)));
  for (GLuint a = 0; a < 3; ++a) gl_.EnableVertexAttribArray(a);
  gl_.GenBuffers(1, &b.ibo);
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ibo);
  gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(std::uint32_t)), indices.data(),
                 GL_DYNAMIC_DRAW);
  gl_.BindVertexArray(0);
  gl_.check("mesh upload");
}

void SceneRenderer::set_view(const ComparativeView& view) {
  surface_mesh_ = view.surface;
  upload(surface_, surface_mesh_);
  upload(tubes_, view.tubes);
}

void SceneRenderer::set_overlay(const Image& overlay) {
  has_overlay_ = overlay.width > 0 && overlay.height > 0;
  if (!has_overlay_) return;
  gl_.BindTexture(GL_TEXTURE_2D, overlay_texture_);
  gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, overlay.width, overlay.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 overlay.pixels.data());
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl_.check("overlay upload");
}

void SceneRenderer::draw(const Camera& camera, int width, int height, const SceneStyle& style) {
  gl_.Viewport(0, 0, width, height);
  gl_.ClearColor(style.background.r, style.background.g, style.background.b, 1.0f);
  gl_.ClearDepth(1.0);
  gl_.DepthMask(GL_TRUE);
  gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl_.Enable(GL_DEPTH_TEST);
  gl_.DepthFunc(GL_LEQUAL);
  gl_.Disable(GL_CULL_FACE);
  gl_.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

  const Mat4 view = camera.view(), projection = camera.projection(float(width) / float(std::max(1, height)));
  gl_.UseProgram(mesh_program_);
  gl_.UniformMatrix4fv(gl_.GetUniformLocation(mesh_program_, "view_matrix"), 1, GL_FALSE, view.m.data());
  gl_.UniformMatrix4fv(gl_.GetUniformLocation(mesh_program_, "projection_matrix"), 1, GL_FALSE, projection.m.data());
  gl_.Uniform1f(gl_.GetUniformLocation(mesh_program_, "ambient"), style.ambient);
  gl_.Uniform1f(gl_.GetUniformLocation(mesh_program_, "diffuse"), style.diffuse);
  gl_.Uniform1f(gl_.GetUniformLocation(mesh_program_, "specular"), style.specular);
  gl_.Uniform1f(gl_.GetUniformLocation(mesh_program_, "shininess"), style.shininess);

  gl_.Disable(GL_BLEND);
  if (style.show_tubes && tubes_.triangles) {
    gl_.BindVertexArray(tubes_.vao);
    gl_.DrawElements(GL_TRIANGLES, GLsizei(tubes_.triangles * 3), GL_UNSIGNED_INT, nullptr);
  }
  if (style.show_surface && surface_.triangles) {
    std::size_t opaque = 0;
    const std::vector<std::uint32_t> order = depth_sorted_indices(surface_mesh_, view, &opaque);
    gl_.BindVertexArray(surface_.vao);
    gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, surface_.ibo);
    gl_.BufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, GLsizeiptr(order.size() * sizeof(std::uint32_t)), order.data());
    gl_.DrawElements(GL_TRIANGLES, GLsizei(opaque * 3), GL_UNSIGNED_INT, nullptr);
    // Transparent triangles, back to front: tested against the depth buffer, not written to it.
    gl_.Enable(GL_BLEND);
    gl_.DepthMask(GL_FALSE);
    gl_.DrawElements(GL_TRIANGLES, GLsizei((surface_.triangles - opaque) * 3), GL_UNSIGNED_INT,
                     reinterpret_cast<void*>(opaque * 3 * sizeof(std::uint32_t)));
    gl_.DepthMask(GL_TRUE);
  }
  if (style.show_overlay && has_overlay_) {
    gl_.Enable(GL_BLEND);
    gl_.Disable(GL_DEPTH_TEST);
    gl_.UseProgram(overlay_program_);
    gl_.ActiveTexture(GL_TEXTURE0);
    gl_.BindTexture(GL_TEXTURE_2D, overlay_texture_);
    gl_.Uniform1i(gl_.GetUniformLocation(overlay_program_, "overlay"), 0);
    gl_.BindVertexArray(overlay_vao_);
    gl_.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    gl_.Enable(GL_DEPTH_TEST);
  }
  gl_.BindVertexArray(0);
  gl_.UseProgram(0);
  gl_.Disable(GL_BLEND);
  gl_.check("SceneRenderer::draw");
}

}  // namespace surfdiff::render
