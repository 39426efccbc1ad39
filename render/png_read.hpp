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

// Any PNG libpng reads, converted to 8-bit RGBA. Throws RenderError naming the file.
Image readPng(const std::filesystem::path& path);
// Writes top-row-first RGBA (the comparison's diff images).
void writePngTopDown(const std::filesystem::path& path, const Image& image);

}  // namespace efgsim::render
