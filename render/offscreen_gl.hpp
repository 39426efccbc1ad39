#pragma once
// A headless OpenGL context (OSMesa, Mesa's llvmpipe: no X server, no GPU) drawing into a 4x
// multisampled framebuffer, resolved and read back bottom row first (OpenGL's order; the
// writers flip while they write, which costs nothing there).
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
  // Binds the multisampled framebuffer and clears it to (r, g, b).
  void begin(float r, float g, float b);
  // Resolves the samples and reads the frame as RGBA, bottom row first (w * h * 4 bytes).
  void read(std::vector<std::uint8_t>& rgba);

private:
  int w_, h_;
  void* ctx_ = nullptr;               // OSMesaContext
  std::vector<std::uint8_t> buffer_;  // OSMesa's own framebuffer (unused for drawing)
  unsigned ms_ = 0, msColor_ = 0, rs_ = 0, rsColor_ = 0;
};

}  // namespace efgsim::render
