// The OSMesa backend: Mesa's llvmpipe drawing into memory, no X server, no GPU. libOSMesa is
// opened at run time (RTLD_LOCAL, so that its gl* symbols stay its own): a build and a binary
// without it still render through EGL, and `--gl osmesa` then says that it is missing.
#include <dlfcn.h>
#include <vector>

#include "render/gl_api.hpp"
#include "render/gl_context.hpp"

namespace efgsim::render {
namespace {

// From GL/osmesa.h (Mesa 11.2 and later), which is not included: it includes GL/gl.h, whose
// prototypes collide with the loaded pointers of gl_api.hpp.
constexpr int kFormat = 0x22, kRgba = 0x1908, kDepthBits = 0x30, kStencilBits = 0x31,
              kProfile = 0x33, kCoreProfile = 0x34, kMajor = 0x36, kMinor = 0x37;
constexpr unsigned kUnsignedByte = 0x1401;  // GL_UNSIGNED_BYTE
constexpr const char* kLibrary = "libOSMesa.so.8";

using CreateFn = void* (*)(const int* attribs, void* share);
using MakeCurrentFn = unsigned char (*)(void* ctx, void* buffer, unsigned type, int w, int h);
using DestroyFn = void (*)(void* ctx);

struct OsMesaLibrary {
  CreateFn create = nullptr;
  MakeCurrentFn makeCurrent = nullptr;
  DestroyFn destroy = nullptr;
  gl_fn::ProcLoader getProc = nullptr;
};

// Opened once and kept: llvmpipe's threads outlive a context.
const OsMesaLibrary& library() {
  static const OsMesaLibrary lib = [] {
    OsMesaLibrary l;
    void* h = dlopen(kLibrary, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      const char* e = dlerror();
      throw GlUnavailable(GlBackend::OsMesa,
                          std::string(e ? e : kLibrary) + " (Debian: apt-get install libosmesa6)");
    }
    l.create = reinterpret_cast<CreateFn>(dlsym(h, "OSMesaCreateContextAttribs"));
    l.makeCurrent = reinterpret_cast<MakeCurrentFn>(dlsym(h, "OSMesaMakeCurrent"));
    l.destroy = reinterpret_cast<DestroyFn>(dlsym(h, "OSMesaDestroyContext"));
    l.getProc = reinterpret_cast<gl_fn::ProcLoader>(dlsym(h, "OSMesaGetProcAddress"));
    if (!l.create || !l.makeCurrent || !l.destroy || !l.getProc)
      throw GlUnavailable(GlBackend::OsMesa,
                          std::string(kLibrary) + " lacks OSMesaCreateContextAttribs");
    return l;
  }();
  return lib;
}

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext(int w, int h) : w_(w), h_(h) {
    const OsMesaLibrary& lib = library();
    const int attribs[] = {kFormat,  kRgba,        kDepthBits, 24, kStencilBits, 8,
                           kProfile, kCoreProfile, kMajor,     3,  kMinor,       3,
                           0};
    ctx_ = lib.create(attribs, nullptr);
    if (!ctx_) throw GlUnavailable(GlBackend::OsMesa, "no OpenGL 3.3 core context");
    // OSMesa needs a colour buffer to be current; drawing goes to OffscreenGl's framebuffer.
    buffer_.assign(static_cast<std::size_t>(w) * h * 4, 0);
    if (!lib.makeCurrent(ctx_, buffer_.data(), kUnsignedByte, w, h)) {
      lib.destroy(ctx_);
      throw GlUnavailable(GlBackend::OsMesa, "the context could not be made current");
    }
    const std::string missing = gl_fn::load(lib.getProc);
    if (!missing.empty()) {
      lib.destroy(ctx_);
      throw GlUnavailable(GlBackend::OsMesa, "the context lacks " + missing);
    }
  }
  ~OsMesaContext() override { library().destroy(ctx_); }
  GlBackend backend() const override { return GlBackend::OsMesa; }
  void makeCurrent() override {
    if (!library().makeCurrent(ctx_, buffer_.data(), kUnsignedByte, w_, h_))
      throw GlUnavailable(GlBackend::OsMesa, "the context could not be made current");
  }

 private:
  void* ctx_ = nullptr;
  int w_ = 0, h_ = 0;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> makeOsMesaContext(int width, int height) {
  return std::make_unique<OsMesaContext>(width, height);
}

}  // namespace efgsim::render
