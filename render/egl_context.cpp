// The EGL backend: Mesa's surfaceless platform (EGL_MESA_platform_surfaceless; no X server, no
// window), an OpenGL 3.3 core context current without a surface (EGL_KHR_surfaceless_context).
// It renders on a GPU's render node when Mesa has a driver for it, else on llvmpipe; the frame
// is OffscreenGl's framebuffer object either way.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <cstring>
#include <mutex>
#include <fmt/format.h>

#include "render/gl_api.hpp"
#include "render/gl_context.hpp"

namespace efgsim::render {
namespace {

const char* errorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    default:
      return "EGL error";
  }
}

[[noreturn]] void fail(const std::string& step) {
  const EGLint e = eglGetError();
  throw GlUnavailable(GlBackend::Egl,
                      fmt::format("{} failed ({} 0x{:04x})", step, errorName(e), e));
}

bool hasExtension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = std::strstr(list, name); p; p = std::strstr(p + n, name))
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

gl_fn::Proc eglProc(const char* name) {
  return eglGetProcAddress(name);
}

// The surfaceless display, initialized; EGL_NO_DISPLAY never escapes.
EGLDisplay surfacelessDisplay() {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(client, "EGL_MESA_platform_surfaceless"))
    throw GlUnavailable(GlBackend::Egl,
                        "no EGL_MESA_platform_surfaceless (Debian: apt-get install libegl-mesa0)");
  auto getDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!getDisplay) throw GlUnavailable(GlBackend::Egl, "no eglGetPlatformDisplayEXT");
  EGLDisplay d = getDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (d == EGL_NO_DISPLAY) fail("eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA)");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(d, &major, &minor)) fail("eglInitialize");
  return d;
}

// The surfaceless display is one per process (EGL returns the same handle) and eglTerminate is
// not counted: contexts alive at the same time (an efgsim view frame and a snapshot of another
// size) count their uses here, and the last one terminates it.
std::mutex displayMutex;
int displayUsers = 0;

EGLDisplay acquireDisplay() {
  std::lock_guard lock(displayMutex);
  EGLDisplay d = surfacelessDisplay();
  ++displayUsers;
  return d;
}

void releaseDisplay(EGLDisplay d) {
  std::lock_guard lock(displayMutex);
  if (--displayUsers == 0) eglTerminate(d);
}

class EglContext final : public GlContext {
 public:
  EglContext() : display_(acquireDisplay()) {
    try {
      create();
    } catch (...) {
      release();
      throw;
    }
  }
  ~EglContext() override { release(); }
  GlBackend backend() const override { return GlBackend::Egl; }
  void makeCurrent() override {
    if (eglGetCurrentContext() != context_ &&
        !eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      fail("eglMakeCurrent(no surface)");
  }

 private:
  void create() {
    const char* ext = eglQueryString(display_, EGL_EXTENSIONS);
    if (!hasExtension(ext, "EGL_KHR_surfaceless_context"))
      throw GlUnavailable(GlBackend::Egl, "the display lacks EGL_KHR_surfaceless_context");
    if (!eglBindAPI(EGL_OPENGL_API)) fail("eglBindAPI(EGL_OPENGL_API)");
    EGLConfig config = EGL_NO_CONFIG_KHR;
    if (!hasExtension(ext, "EGL_KHR_no_config_context")) {
      const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_DONT_CARE,
                             EGL_NONE};
      EGLint n = 0;
      if (!eglChooseConfig(display_, want, &config, 1, &n) || n < 1) fail("eglChooseConfig");
    }
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                              3,
                              EGL_CONTEXT_MINOR_VERSION,
                              3,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK,
                              EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                              EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, attribs);
    if (context_ == EGL_NO_CONTEXT) fail("eglCreateContext(OpenGL 3.3 core)");
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      fail("eglMakeCurrent(no surface)");
    const std::string missing = gl_fn::load(eglProc);
    if (!missing.empty()) throw GlUnavailable(GlBackend::Egl, "the context lacks " + missing);
  }
  void release() {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
    releaseDisplay(display_);
    eglReleaseThread();
  }

  EGLDisplay display_;
  EGLContext context_ = EGL_NO_CONTEXT;
};

}  // namespace

std::unique_ptr<GlContext> makeEglContext() {
  return std::make_unique<EglContext>();
}

}  // namespace efgsim::render
