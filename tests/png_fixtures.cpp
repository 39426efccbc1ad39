#include "tests/png_fixtures.hpp"

#include <png.h>
#include <algorithm>
#include <array>
#include <csetjmp>
#include <cstdio>
#include <map>
#include <stdexcept>

namespace efgsim::test {
namespace fs = std::filesystem;

namespace {

using Rgba = std::array<std::uint8_t, 4>;

Rgba pixel(const render::Image& im, std::size_t k) {
  return {im.rgba[4 * k], im.rgba[4 * k + 1], im.rgba[4 * k + 2], im.rgba[4 * k + 3]};
}

bool isGray(const render::Image& im) {
  for (std::size_t k = 0; k < im.rgba.size() / 4; ++k)
    if (const Rgba p = pixel(im, k); p[0] != p[1] || p[1] != p[2]) return false;
  return true;
}

bool isOpaque(const render::Image& im) {
  for (std::size_t k = 0; k < im.rgba.size() / 4; ++k)
    if (pixel(im, k)[3] != 255) return false;
  return true;
}

bool fitsDepth(const render::Image& im, int depth) {
  if (depth >= 8) return true;
  const int step = 255 / ((1 << depth) - 1);
  for (std::size_t k = 0; k < im.rgba.size() / 4; ++k)
    if (pixel(im, k)[0] % step != 0) return false;
  return true;
}

// A minimal ICC header (ICC.1:2010 section 7.2) with no tags: what png_set_iCCP accepts.
std::vector<png_byte> iccProfile(bool gray) {
  std::vector<png_byte> p(132, 0);
  auto put = [&](std::size_t at, const char* four) { std::copy_n(four, 4, p.begin() + at); };
  auto put32 = [&](std::size_t at, std::uint32_t v) {
    for (int b = 0; b < 4; ++b) p[at + b] = static_cast<png_byte>(v >> (24 - 8 * b));
  };
  put32(0, 132);
  put32(8, 0x02100000);
  put(12, "mntr");
  put(16, gray ? "GRAY" : "RGB ");
  put(20, "XYZ ");
  put(36, "acsp");
  put32(68, 0x0000F6D6);  // D50 illuminant
  put32(72, 0x00010000);
  put32(76, 0x0000D32D);
  return p;
}

void putSample(std::vector<png_byte>& row, std::size_t index, int depth, int v8, int lowByte) {
  if (depth == 16) {
    const int v = lowByte < 0 ? v8 * 257 : v8 * 256 + lowByte;
    row[2 * index] = static_cast<png_byte>(v >> 8);
    row[2 * index + 1] = static_cast<png_byte>(v & 0xff);
  } else if (depth == 8) {
    row[index] = static_cast<png_byte>(v8);
  } else {  // packed, most significant bits first
    const int v = v8 / (255 / ((1 << depth) - 1)), perByte = 8 / depth;
    const int shift = 8 - depth * (1 + static_cast<int>(index % perByte));
    row[index / perByte] = static_cast<png_byte>(row[index / perByte] | (v << shift));
  }
}

// The samples of one pixel in the format's channel order (palette: the index).
std::vector<int> samples(const Rgba& p, int type, const std::map<Rgba, int>& palette) {
  switch (type) {
    case PNG_COLOR_TYPE_GRAY:
      return {p[0]};
    case PNG_COLOR_TYPE_GRAY_ALPHA:
      return {p[0], p[3]};
    case PNG_COLOR_TYPE_RGB:
      return {p[0], p[1], p[2]};
    case PNG_COLOR_TYPE_PALETTE:
      return {palette.at(p)};
    default:
      return {p[0], p[1], p[2], p[3]};
  }
}

void setPalette(png_structp png, png_infop info, const std::map<Rgba, int>& index) {
  std::vector<png_color> colours(index.size());
  std::vector<png_byte> alpha(index.size());
  bool translucent = false;
  for (const auto& [c, k] : index) {
    colours[k] = {c[0], c[1], c[2]};
    alpha[k] = c[3];
    translucent = translucent || c[3] != 255;
  }
  png_set_PLTE(png, info, colours.data(), static_cast<int>(colours.size()));
  if (translucent) png_set_tRNS(png, info, alpha.data(), static_cast<int>(alpha.size()), nullptr);
}

void setChunk(png_structp png, png_infop info, ColourChunk chunk,
              const std::vector<png_byte>& icc) {
  if (chunk == ColourChunk::Gamma1) png_set_gAMA(png, info, 1.0);
  if (chunk == ColourChunk::Srgb) png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  if (chunk == ColourChunk::Iccp)
    png_set_iCCP(png, info, "test", PNG_COMPRESSION_TYPE_BASE, icc.data(),
                 static_cast<png_uint_32>(icc.size()));
}

// The rows of `image` in `f`'s layout.
std::vector<std::vector<png_byte>> packRows(const render::Image& image, const PngFormat& f,
                                            const std::map<Rgba, int>& palette) {
  const int channels = static_cast<int>(samples(pixel(image, 0), f.colourType, palette).size());
  const std::size_t rowBytes = (std::size_t(image.width) * channels * f.bitDepth + 7) / 8;
  std::vector<std::vector<png_byte>> rows(image.height, std::vector<png_byte>(rowBytes, 0));
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::vector<int> s =
          samples(pixel(image, std::size_t(y) * image.width + x), f.colourType, palette);
      for (int c = 0; c < channels; ++c)
        putSample(rows[y], std::size_t(x) * channels + c, f.bitDepth, s[c], f.lowByte);
    }
  return rows;
}

// libpng's write state; errors longjmp to the writer's setjmp, after which this releases it.
struct Writer {
  std::FILE* file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  explicit Writer(const fs::path& path) {
    file = std::fopen(path.c_str(), "wb");
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    info = png ? png_create_info_struct(png) : nullptr;
    if (!file || !info) {
      release();
      throw std::runtime_error("cannot write " + path.string());
    }
    png_init_io(png, file);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  ~Writer() { release(); }
  void release() {
    png_destroy_write_struct(&png, &info);
    if (file) std::fclose(file);
    file = nullptr;
  }
};

}  // namespace

std::string PngFormat::name() const {
  static const std::map<int, std::string> types{
      {0, "gray"}, {2, "rgb"}, {3, "palette"}, {4, "grayalpha"}, {6, "rgba"}};
  static const char* chunks[] = {"", "_gama1", "_srgb", "_iccp"};
  return types.at(colourType) + std::to_string(bitDepth) + (interlaced ? "_adam7" : "") +
         chunks[static_cast<int>(chunk)] + (lowByte >= 0 ? "_low" + std::to_string(lowByte) : "");
}

void writeTestPng(const fs::path& path, const render::Image& image, const PngFormat& f) {
  std::map<Rgba, int> palette;
  if (f.colourType == PNG_COLOR_TYPE_PALETTE)
    for (std::size_t k = 0; k < image.rgba.size() / 4; ++k)
      palette.emplace(pixel(image, k), static_cast<int>(palette.size()));
  std::vector<std::vector<png_byte>> rows = packRows(image, f, palette);
  std::vector<png_bytep> pointers;
  for (auto& r : rows) pointers.push_back(r.data());
  const std::vector<png_byte> icc = iccProfile((f.colourType & PNG_COLOR_MASK_COLOR) == 0);
  Writer w(path);
  if (setjmp(png_jmpbuf(w.png))) throw std::runtime_error("libpng failed writing " + path.string());
  png_set_IHDR(w.png, w.info, image.width, image.height, f.bitDepth, f.colourType,
               f.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (f.colourType == PNG_COLOR_TYPE_PALETTE) setPalette(w.png, w.info, palette);
  setChunk(w.png, w.info, f.chunk, icc);
  png_write_info(w.png, w.info);
  png_set_interlace_handling(w.png);
  png_write_image(w.png, pointers.data());
  png_write_end(w.png, nullptr);
}

void writeHeaderOnly(const fs::path& path, unsigned width, unsigned height) {
  Writer w(path);
  if (setjmp(png_jmpbuf(w.png))) throw std::runtime_error("libpng failed writing " + path.string());
  png_set_IHDR(w.png, w.info, width, height, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(w.png, w.info);
  const png_byte idat[16] = {};  // read no further than the header: the content does not matter
  png_write_chunk(w.png, reinterpret_cast<png_const_bytep>("IDAT"), idat, sizeof idat);
  png_write_chunk(w.png, reinterpret_cast<png_const_bytep>("IEND"), nullptr, 0);
}

render::Image colourWithAlpha() {
  render::Image im{7, 5, {}};
  for (int k = 0; k < 35; ++k)
    im.rgba.insert(im.rgba.end(), {std::uint8_t(7 * k), std::uint8_t(255 - 5 * k),
                                   std::uint8_t(37 * k % 256), std::uint8_t(255 - 7 * (k % 9))});
  return im;
}

render::Image opaque(render::Image image) {
  for (std::size_t p = 3; p < image.rgba.size(); p += 4) image.rgba[p] = 255;
  return image;
}

render::Image grayWithAlpha() {
  render::Image im{7, 5, {}};
  for (int k = 0; k < 35; ++k) {
    const auto g = std::uint8_t(7 * k + 3);
    im.rgba.insert(im.rgba.end(), {g, g, g, std::uint8_t(255 - 11 * (k % 7))});
  }
  return im;
}

render::Image blackAndWhite() {
  render::Image im{7, 5, {}};
  for (int k = 0; k < 35; ++k) {
    const std::uint8_t g = (k * k) % 3 == 0 ? 255 : 0;
    im.rgba.insert(im.rgba.end(), {g, g, g, 255});
  }
  return im;
}

std::vector<PngFormat> formatsFor(const render::Image& image) {
  const bool gray = isGray(image), opaqueImage = isOpaque(image);
  std::vector<std::pair<int, int>> layouts;  // colour type, bit depth
  for (int depth : {1, 2, 4, 8, 16}) {
    if (depth == 8) layouts.emplace_back(PNG_COLOR_TYPE_PALETTE, depth);
    if (depth >= 8) layouts.emplace_back(PNG_COLOR_TYPE_RGBA, depth);
    if (depth >= 8 && opaqueImage) layouts.emplace_back(PNG_COLOR_TYPE_RGB, depth);
    if (depth >= 8 && gray) layouts.emplace_back(PNG_COLOR_TYPE_GRAY_ALPHA, depth);
    if (gray && opaqueImage && fitsDepth(image, depth))
      layouts.emplace_back(PNG_COLOR_TYPE_GRAY, depth);
  }
  std::vector<PngFormat> formats;
  for (const auto& [type, depth] : layouts)
    for (ColourChunk chunk :
         {ColourChunk::None, ColourChunk::Gamma1, ColourChunk::Srgb, ColourChunk::Iccp})
      for (bool interlaced : {false, true}) formats.push_back({type, depth, interlaced, chunk, -1});
  return formats;
}

}  // namespace efgsim::test
