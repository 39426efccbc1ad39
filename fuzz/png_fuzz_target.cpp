// The fuzz target of compare's PNG reader (render/png_read.hpp): arbitrary bytes as a PNG
// file. It may only end in an image within the documented limits or a RenderError; a header
// claiming more than kMaxPngPixels is refused before the pixels are allocated (fuzz.sh's
// -malloc_limit_mb=256 makes a larger allocation a finding).
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "fuzz/fuzz_util.hpp"
#include "render/gl_context.hpp"
#include "render/png_read.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using efgsim::fuzz::check;
  static const std::string file = (efgsim::fuzz::privateDir() / "input.png").string();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const efgsim::render::Image im = efgsim::render::readPng(file);
    check(im.width > 0 && im.height > 0);
    check(static_cast<std::uint32_t>(im.width) <= efgsim::render::kMaxPngSide);
    check(static_cast<std::uint32_t>(im.height) <= efgsim::render::kMaxPngSide);
    const auto pixels =
        static_cast<std::uint64_t>(im.width) * static_cast<std::uint64_t>(im.height);
    check(pixels <= efgsim::render::kMaxPngPixels);
    check(im.rgba.size() == 4 * pixels);
  } catch (const efgsim::render::RenderError& e) {
    check(*e.what() != '\0');
  }
  return 0;
}
