#include "render/gl_api.hpp"

#include <cstdio>
#include <stdexcept>

namespace surfdiff::render {

GlApi GlApi::load(GetProcAddress get) {
  if (!get) throw std::runtime_error("OpenGL: no get-proc-address function");
  GlApi gl;
#define SURFDIFF_GL_LOAD(type, name)                                                       \
  gl.name = reinterpret_cast<type>(get("gl" #name));                                       \
  if (!gl.name) throw std::runtime_error("OpenGL: the driver does not provide gl" #name);
  SURFDIFF_GL_FUNCTIONS(SURFDIFF_GL_LOAD)
#undef SURFDIFF_GL_LOAD
  return gl;
}

void GlApi::check(const char* what) const {
  const GLenum e = GetError();
  if (e == GL_NO_ERROR) return;
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", unsigned(e));
  throw std::runtime_error(std::string(what) + ": GL error " + code);
}

std::string GlApi::describe() const {
  auto str = [&](GLenum what) {
    const GLubyte* s = GetString(what);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return str(GL_VERSION) + " / " + str(GL_RENDERER);
}

}  // namespace surfdiff::render
