#include "render/png_read.hpp"

#include <algorithm>
#include <cstdio>
#include <png.h>

#include "render/image_output.hpp"
#include "render/offscreen_gl.hpp"

namespace efgsim::render {

Image readPng(const std::filesystem::path& path) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path.c_str()))
    throw RenderError(path.string() + ": not a readable PNG (" + img.message + ")");
  img.format = PNG_FORMAT_RGBA;
  Image out;
  out.width = static_cast<int>(img.width);
  out.height = static_cast<int>(img.height);
  if (out.width <= 0 || out.height <= 0 || out.width > 16384 || out.height > 16384) {
    png_image_free(&img);
    throw RenderError(path.string() + ": unsupported image size");
  }
  out.rgba.resize(PNG_IMAGE_SIZE(img));
  if (!png_image_finish_read(&img, nullptr, out.rgba.data(), 0, nullptr)) {
    png_image_free(&img);
    throw RenderError(path.string() + ": " + img.message);
  }
  return out;
}

void writePngTopDown(const std::filesystem::path& path, const Image& image) {
  // writePng takes OpenGL's bottom-first rows: hand it the rows reversed.
  std::vector<std::uint8_t> bottomFirst(image.rgba.size());
  const std::size_t row = static_cast<std::size_t>(image.width) * 4;
  for (int y = 0; y < image.height; ++y)
    std::copy_n(image.rgba.data() + y * row, row, bottomFirst.data() + (image.height - 1 - y) * row);
  writePng(path, image.width, image.height, bottomFirst);
}

}  // namespace efgsim::render
