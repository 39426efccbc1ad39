#pragma once
// PNG files written with libpng's low-level API in any colour type, bit depth, interlacing and
// colour-space chunk, from one logical 8-bit RGBA image: the reader's and compare's tests.
#include <filesystem>
#include <string>
#include <vector>

#include "render/png_read.hpp"

namespace efgsim::test {

enum class ColourChunk { None, Gamma1, Srgb, Iccp };

struct PngFormat {
  int colourType = 6;  // PNG_COLOR_TYPE_*: 0 gray, 2 RGB, 3 palette, 4 gray+alpha, 6 RGBA
  int bitDepth = 8;
  bool interlaced = false;
  ColourChunk chunk = ColourChunk::None;
  int lowByte = -1;          // 16-bit samples: v * 257 (-1), or v * 256 + lowByte
  std::string name() const;  // e.g. "rgba16_adam7_gama1"
};

// Writes `image` in `format`; the image must be representable in it (gray formats: R = G = B,
// formats without alpha: A = 255, bit depth d < 8: multiples of 255 / (2^d - 1)).
void writeTestPng(const std::filesystem::path& path, const render::Image& image,
                  const PngFormat& format);
// The signature and IHDR of a w x h RGBA image, then 16 bytes of IDAT and IEND: a header that
// promises pixels the file does not hold.
void writeHeaderOnly(const std::filesystem::path& path, unsigned w, unsigned h);

// Test images (7 x 5: odd, so that every Adam7 pass is partial).
render::Image colourWithAlpha();            // 35 distinct colours, alpha varying
render::Image opaque(render::Image image);  // alpha set to 255
render::Image grayWithAlpha();
render::Image blackAndWhite();  // 0 or 255 gray, opaque: every bit depth

// Every format that holds `image` exactly (from its colours and alpha), with and without the
// colour-space chunks and interlacing.
std::vector<PngFormat> formatsFor(const render::Image& image);

}  // namespace efgsim::test
