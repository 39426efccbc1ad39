#pragma once
// Where the renderer's OpenGL 3.3 core context comes from: EGL on Mesa's surfaceless platform
// (no X server; a GPU's driver when there is one, llvmpipe otherwise) or OSMesa (llvmpipe,
// loaded at run time: Debian's Mesa after 25.1 no longer ships it). Either draws into the
// framebuffer object of OffscreenGl (render/offscreen_gl.hpp); painter, overlay and outputs are
// the same for both.
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace efgsim::render {

enum class GlBackend { Auto, Egl, OsMesa };

// "auto", "egl", "osmesa"; nullopt for anything else.
std::optional<GlBackend> parseGlBackend(std::string_view text);
const char* glBackendName(GlBackend b);

struct RenderError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A backend that cannot give a context: `backend` names it (Auto when neither could); what()
// is "egl: why" (for Auto both reasons), `reason` the why alone.
struct GlUnavailable : RenderError {
  GlUnavailable(GlBackend b, const std::string& why)
      : RenderError(std::string(glBackendName(b)) + ": " + why), backend(b), reason(why) {}
  GlBackend backend;
  std::string reason;
};

// A current OpenGL 3.3 core context with the gl_fn pointers loaded; destroying it releases it.
class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual GlBackend backend() const = 0;
  // Makes this context the thread's current one (several may live on one thread: a snapshot
  // beside efgsim view's frames); throws GlUnavailable.
  virtual void makeCurrent() = 0;
  // "egl" or "osmesa", and for auto why EGL was passed over.
  const std::string& description() const { return description_; }
  // GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core
  // Profile) Mesa 22.3.6".
  std::string renderer() const;
  void setDescription(std::string d) { description_ = std::move(d); }

 private:
  std::string description_;
};

// llvmpipe rasterises in the drawing thread (LP_NUM_THREADS=0) unless the environment already
// sets LP_NUM_THREADS: efgsim's frames are a few thousand triangles, for which handing tiles
// to rasteriser threads (one per core by default) costs more than it saves, and those threads
// take the cores from ffmpeg's encoder (docs/results/performance.md, "llvmpipe's threads";
// GPU drivers ignore the variable). Mesa reads it when the first context is made: call this
// from main() before any other thread starts (setenv is not thread-safe).
void preferInlineRasterizer();

// Each throws GlUnavailable naming the backend and the step that failed.
std::unique_ptr<GlContext> makeEglContext();
std::unique_ptr<GlContext> makeOsMesaContext(int width, int height);
// Auto: EGL, else OSMesa (docs/image-regression.md, "OpenGL backends", says why); the others
// exactly the one asked for.
std::unique_ptr<GlContext> makeGlContext(GlBackend b, int width, int height);

}  // namespace efgsim::render
