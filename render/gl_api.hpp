// The OpenGL 3.3 core functions surfdiff draws with, as a table loaded by get-proc-address.
#pragma once

// The OpenGL 3.3 core functions surfdiff draws with, as a table loaded through a get-proc-address
// callback: OSMesaGetProcAddress off-screen, glfwGetProcAddress in a window. No code in render/
// calls a gl* symbol directly, so OSMesa's exported GL API cannot shadow the window's driver.

#include <GL/glcorearb.h>  // for the GL types, constants and PFNGL...PROC typedefs (no prototypes)

#include <string>

namespace surfdiff::render {

// The signature shared by glfwGetProcAddress and OSMesaGetProcAddress.
using GlProc = void (*)();
using GetProcAddress = GlProc (*)(const char* name);

#define SURFDIFF_GL_FUNCTIONS(X)                                                                 \
  X(PFNGLGETERRORPROC, GetError)                                                                 \
  X(PFNGLGETSTRINGPROC, GetString)                                                               \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                                           \
  X(PFNGLCLEARPROC, Clear)                                                                       \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                                             \
  X(PFNGLCLEARDEPTHPROC, ClearDepth)                                                             \
  X(PFNGLENABLEPROC, Enable)                                                                     \
  X(PFNGLDISABLEPROC, Disable)                                                                   \
  X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)                                               \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                                               \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                                               \
  X(PFNGLVIEWPORTPROC, Viewport)                                                                 \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                                             \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                                                             \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                                           \
  X(PFNGLFINISHPROC, Finish)                                                                     \
  X(PFNGLCREATESHADERPROC, CreateShader)                                                         \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                                         \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                                       \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                                           \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                                 \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                                         \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                                       \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                                         \
  X(PFNGLBINDATTRIBLOCATIONPROC, BindAttribLocation)                                             \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                                           \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                                         \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                                               \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                                       \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                                             \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                                             \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                                               \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                                               \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                                                               \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                                 \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                                   \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                                   \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                                             \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                                             \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                                             \
  X(PFNGLBUFFERDATAPROC, BufferData)                                                             \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                                       \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                                       \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                                           \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                                   \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                                                         \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                                             \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                                   \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                                   \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                                             \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                                     \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                                   \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                                                   \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                                                 \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                                                 \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                                           \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)                     \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                                           \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                                           \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                                     \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                                       \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                                             \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)

// One pointer per function, named without the gl prefix: gl.Clear(GL_COLOR_BUFFER_BIT).
struct GlApi {
#define SURFDIFF_GL_MEMBER(type, name) type name = nullptr;
  SURFDIFF_GL_FUNCTIONS(SURFDIFF_GL_MEMBER)
#undef SURFDIFF_GL_MEMBER

  // Loads every function of the table in the current context; throws std::runtime_error
  // naming the first function the driver does not provide.
  static GlApi load(GetProcAddress get);

  // Throws std::runtime_error("<what>: GL error 0x....") if the GL error flag is set.
  void check(const char* what) const;
  // "4.5 (Core Profile) Mesa 22.3.6 / llvmpipe (...)".
  std::string describe() const;
};

}  // namespace surfdiff::render
