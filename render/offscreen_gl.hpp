#pragma once
// A headless OpenGL context (EGL surfaceless or OSMesa, render/gl_context.hpp) drawing into an
// offscreen framebuffer with a stencil buffer, read back bottom row first (OpenGL's order; the
// writers flip while they write, which costs nothing there). Anti-aliasing is the painter's
// (analytic coverage) and ImGui's own.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include "render/gl_context.hpp"

namespace efgsim::render {

class OffscreenGl {
 public:
  // Throws RenderError (a bad size, an incomplete framebuffer) or GlUnavailable (the backend).
  OffscreenGl(int width, int height, GlBackend backend = GlBackend::Auto);
  ~OffscreenGl();
  OffscreenGl(const OffscreenGl&) = delete;
  OffscreenGl& operator=(const OffscreenGl&) = delete;

  int width() const { return w_; }
  int height() const { return h_; }
  // Which backend, and the GL renderer it reached (for `check --render` and `render`).
  const GlContext& context() const { return *ctx_; }
  // Makes the context current (several may live on one thread), binds the framebuffer and
  // clears it to (r, g, b), the stencil to 0.
  void begin(float r, float g, float b);
  // Makes the context current: before destroying what was made in it (painter, overlay).
  void makeCurrent() { ctx_->makeCurrent(); }
  // Reads the frame as RGBA, bottom row first (w * h * 4 bytes).
  void read(std::vector<std::uint8_t>& rgba);

 private:
  int w_, h_;
  std::unique_ptr<GlContext> ctx_;
  unsigned ms_ = 0, msColor_ = 0, rsColor_ = 0;  // framebuffer, colour, depth-stencil
};

}  // namespace efgsim::render
