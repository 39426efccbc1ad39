#pragma once
// The OpenGL 3.3 core functions the renderer (painter, offscreen framebuffer, the Dear ImGui GL3
// backend) calls, as pointers that the current context's backend fills in (OSMesaGetProcAddress
// or eglGetProcAddress, render/gl_context.hpp). No GL library is linked: OSMesa's and glvnd's
// libOpenGL both export gl* symbols that dispatch only to their own contexts, so a direct call
// would reach the wrong one. A function missing from this list does not compile (glcorearb.h
// declares no prototypes here). One context is current per process at a time.
#ifdef GL_GLEXT_PROTOTYPES
#error "render/gl_api.hpp: the GL functions are pointers; do not define GL_GLEXT_PROTOTYPES"
#endif
#include <GL/glcorearb.h>
#include <string>

// X(type, name): every function called; EFGSIM_GL_OPTIONAL: those a 3.3 context may lack.
#define EFGSIM_GL_FUNCTIONS(X)                                                 \
  X(PFNGLACTIVETEXTUREPROC, glActiveTexture)                                   \
  X(PFNGLATTACHSHADERPROC, glAttachShader)                                     \
  X(PFNGLBINDBUFFERPROC, glBindBuffer)                                         \
  X(PFNGLBINDFRAMEBUFFERPROC, glBindFramebuffer)                               \
  X(PFNGLBINDRENDERBUFFERPROC, glBindRenderbuffer)                             \
  X(PFNGLBINDSAMPLERPROC, glBindSampler)                                       \
  X(PFNGLBINDTEXTUREPROC, glBindTexture)                                       \
  X(PFNGLBINDVERTEXARRAYPROC, glBindVertexArray)                               \
  X(PFNGLBLENDEQUATIONPROC, glBlendEquation)                                   \
  X(PFNGLBLENDEQUATIONSEPARATEPROC, glBlendEquationSeparate)                   \
  X(PFNGLBLENDFUNCSEPARATEPROC, glBlendFuncSeparate)                           \
  X(PFNGLBUFFERDATAPROC, glBufferData)                                         \
  X(PFNGLBUFFERSUBDATAPROC, glBufferSubData)                                   \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, glCheckFramebufferStatus)                 \
  X(PFNGLCLEARPROC, glClear)                                                   \
  X(PFNGLCLEARCOLORPROC, glClearColor)                                         \
  X(PFNGLCLEARSTENCILPROC, glClearStencil)                                     \
  X(PFNGLCOMPILESHADERPROC, glCompileShader)                                   \
  X(PFNGLCREATEPROGRAMPROC, glCreateProgram)                                   \
  X(PFNGLCREATESHADERPROC, glCreateShader)                                     \
  X(PFNGLDELETEBUFFERSPROC, glDeleteBuffers)                                   \
  X(PFNGLDELETEFRAMEBUFFERSPROC, glDeleteFramebuffers)                         \
  X(PFNGLDELETEPROGRAMPROC, glDeleteProgram)                                   \
  X(PFNGLDELETERENDERBUFFERSPROC, glDeleteRenderbuffers)                       \
  X(PFNGLDELETESHADERPROC, glDeleteShader)                                     \
  X(PFNGLDELETETEXTURESPROC, glDeleteTextures)                                 \
  X(PFNGLDELETEVERTEXARRAYSPROC, glDeleteVertexArrays)                         \
  X(PFNGLDETACHSHADERPROC, glDetachShader)                                     \
  X(PFNGLDISABLEPROC, glDisable)                                               \
  X(PFNGLDRAWARRAYSPROC, glDrawArrays)                                         \
  X(PFNGLDRAWELEMENTSPROC, glDrawElements)                                     \
  X(PFNGLDRAWELEMENTSBASEVERTEXPROC, glDrawElementsBaseVertex)                 \
  X(PFNGLENABLEPROC, glEnable)                                                 \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, glEnableVertexAttribArray)               \
  X(PFNGLFINISHPROC, glFinish)                                                 \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, glFramebufferRenderbuffer)               \
  X(PFNGLGENBUFFERSPROC, glGenBuffers)                                         \
  X(PFNGLGENFRAMEBUFFERSPROC, glGenFramebuffers)                               \
  X(PFNGLGENRENDERBUFFERSPROC, glGenRenderbuffers)                             \
  X(PFNGLGENTEXTURESPROC, glGenTextures)                                       \
  X(PFNGLGENVERTEXARRAYSPROC, glGenVertexArrays)                               \
  X(PFNGLGETATTRIBLOCATIONPROC, glGetAttribLocation)                           \
  X(PFNGLGETERRORPROC, glGetError)                                             \
  X(PFNGLGETINTEGERVPROC, glGetIntegerv)                                       \
  X(PFNGLGETPROGRAMINFOLOGPROC, glGetProgramInfoLog)                           \
  X(PFNGLGETPROGRAMIVPROC, glGetProgramiv)                                     \
  X(PFNGLGETSHADERINFOLOGPROC, glGetShaderInfoLog)                             \
  X(PFNGLGETSHADERIVPROC, glGetShaderiv)                                       \
  X(PFNGLGETSTRINGPROC, glGetString)                                           \
  X(PFNGLGETSTRINGIPROC, glGetStringi)                                         \
  X(PFNGLGETUNIFORMLOCATIONPROC, glGetUniformLocation)                         \
  X(PFNGLISENABLEDPROC, glIsEnabled)                                           \
  X(PFNGLLINKPROGRAMPROC, glLinkProgram)                                       \
  X(PFNGLPIXELSTOREIPROC, glPixelStorei)                                       \
  X(PFNGLPOLYGONMODEPROC, glPolygonMode)                                       \
  X(PFNGLREADPIXELSPROC, glReadPixels)                                         \
  X(PFNGLRENDERBUFFERSTORAGEPROC, glRenderbufferStorage)                       \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, glRenderbufferStorageMultisample) \
  X(PFNGLSCISSORPROC, glScissor)                                               \
  X(PFNGLSHADERSOURCEPROC, glShaderSource)                                     \
  X(PFNGLSTENCILFUNCPROC, glStencilFunc)                                       \
  X(PFNGLSTENCILOPPROC, glStencilOp)                                           \
  X(PFNGLTEXIMAGE2DPROC, glTexImage2D)                                         \
  X(PFNGLTEXPARAMETERIPROC, glTexParameteri)                                   \
  X(PFNGLUNIFORM1IPROC, glUniform1i)                                           \
  X(PFNGLUNIFORM2FPROC, glUniform2f)                                           \
  X(PFNGLUNIFORMMATRIX4FVPROC, glUniformMatrix4fv)                             \
  X(PFNGLUSEPROGRAMPROC, glUseProgram)                                         \
  X(PFNGLVERTEXATTRIBPOINTERPROC, glVertexAttribPointer)                       \
  X(PFNGLVIEWPORTPROC, glViewport)
// glClipControl is GL 4.5; ImGui calls it only on a context of that version.
#define EFGSIM_GL_OPTIONAL(X) X(PFNGLCLIPCONTROLPROC, glClipControl)

namespace efgsim::gl_fn {
#define EFGSIM_GL_DECLARE(type, name) extern type name;
EFGSIM_GL_FUNCTIONS(EFGSIM_GL_DECLARE)
EFGSIM_GL_OPTIONAL(EFGSIM_GL_DECLARE)
#undef EFGSIM_GL_DECLARE

using Proc = void (*)();
using ProcLoader = Proc (*)(const char* name);
// Fills every pointer from the context just made current; returns the name of the first
// required function the context does not give ("" when all are there).
std::string load(ProcLoader loader);
}  // namespace efgsim::gl_fn

// glClear(...) anywhere below calls the loaded pointer.
using namespace efgsim::gl_fn;  // NOLINT(google-global-names-in-headers)
