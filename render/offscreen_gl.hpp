#pragma once
// A headless OpenGL context (OSMesa, Mesa's llvmpipe: no X server, no GPU) drawing into an
// offscreen framebuffer with a stencil buffer, read back bottom row first (OpenGL's order; the
// writers flip while they write, which costs nothing there). Anti-aliasing is the painter's
// (analytic coverage) and ImGui's own.
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace efgsim::render {

struct RenderError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class OffscreenGl {
public:
  OffscreenGl(int width, int height);  // throws RenderError
  ~OffscreenGl();
  OffscreenGl(const OffscreenGl&) = delete;
  OffscreenGl& operator=(const OffscreenGl&) = delete;

  int width() const { return w_; }
  int height() const { return h_; }
  // Binds the framebuffer and clears it to (r, g, b), the stencil to 0.
  void begin(float r, float g, float b);
  // Reads the frame as RGBA, bottom row first (w * h * 4 bytes).
  void read(std::vector<std::uint8_t>& rgba);

private:
  int w_, h_;
  void* ctx_ = nullptr;               // OSMesaContext
  std::vector<std::uint8_t> buffer_;  // OSMesa's own framebuffer (unused for drawing)
  unsigned ms_ = 0, msColor_ = 0, rsColor_ = 0;  // framebuffer, colour, depth-stencil
};

}  // namespace efgsim::render
