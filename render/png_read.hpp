#pragma once
// Reading PNG files back (libpng), for image comparison.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace efgsim::render {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // top row first
};

// Largest image read: 16384 on a side and 8192 x 8192 pixels (256 MiB of RGBA; the renderer
// draws at most 8192 x 8192). Checked from the header, before the pixels are allocated.
inline constexpr std::uint32_t kMaxPngSide = 16384;
inline constexpr std::uint64_t kMaxPngPixels = 8192ull * 8192ull;

// The stored sample values of any PNG (every colour type and bit depth, interlaced or not) as
// 8-bit RGBA, with no colour-space conversion: gAMA, cHRM, sRGB and iCCP are ignored, a palette
// is expanded, gray is copied to R, G and B, tRNS becomes alpha and a missing alpha is 255.
// 16-bit samples keep their high byte (v >> 8): 16-bit files are compared in the 8-bit units
// of compare's --threshold, and two 16-bit values that differ only in the low byte read the
// same (an 8-bit value v written as 16 bits, v * 257, reads back as v).
// Only a regular file is opened (a FIFO or device is refused without blocking), and it must be
// complete up to IEND. Throws RenderError naming the file.
Image readPng(const std::filesystem::path& path);
// Writes top-row-first RGBA (the comparison's diff images).
void writePngTopDown(const std::filesystem::path& path, const Image& image);

}  // namespace efgsim::render
