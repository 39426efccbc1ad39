// render::readPng: the stored sample values of every PNG layout, refused sizes and damaged files.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "render/offscreen_gl.hpp"
#include "render/png_read.hpp"
#include "tests/png_fixtures.hpp"

namespace fs = std::filesystem;
using efgsim::render::Image;
using efgsim::render::readPng;
using efgsim::render::RenderError;
using namespace efgsim::test;

namespace {

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / ("efgsim-pngread-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// The message of the RenderError that reading `path` throws ("" if it reads).
std::string readError(const fs::path& path) {
  try {
    readPng(path);
  } catch (const RenderError& e) {
    return e.what();
  }
  return "";
}

long peakRssKiB() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

void checkEveryFormatReadsAs(const Image& image) {
  const fs::path dir = scratch();
  for (const PngFormat& f : formatsFor(image)) {
    const fs::path file = dir / (f.name() + ".png");
    writeTestPng(file, image, f);
    const Image read = readPng(file);
    EXPECT_EQ(read.width, image.width) << f.name();
    EXPECT_EQ(read.height, image.height) << f.name();
    EXPECT_EQ(read.rgba, image.rgba) << f.name();
  }
  fs::remove_all(dir);
}

}  // namespace

// The same pixels stored as 8- or 16-bit RGBA, RGB, gray, gray+alpha, palette (with tRNS), 1- to
// 16-bit gray, interlaced or not, with gAMA 1.0, sRGB or iCCP, read as the same 8-bit RGBA:
// the stored values, no colour-space conversion (the simplified libpng API converted 16-bit and
// gAMA 1.0 data as linear light).
TEST(PngRead, EveryLayoutOfTheSamePixelsReadsTheStoredValues) {
  checkEveryFormatReadsAs(colourWithAlpha());
  checkEveryFormatReadsAs(opaque(colourWithAlpha()));
  checkEveryFormatReadsAs(grayWithAlpha());
  checkEveryFormatReadsAs(opaque(grayWithAlpha()));
  checkEveryFormatReadsAs(blackAndWhite());
  EXPECT_GE(formatsFor(blackAndWhite()).size(), 5u * 8u) << "gray 1, 2, 4, 8, 16 bits and more";
}

// 16-bit samples are read by their high byte (png_read.hpp): values that differ only in the low
// byte read alike; a difference in the high byte is seen.
TEST(PngRead, SixteenBitSamplesAreReadByTheirHighByte) {
  const fs::path dir = scratch();
  const Image image = colourWithAlpha();
  for (int type : {0, 2, 4, 6}) {
    const Image im = (type & 2) ? (type & 4 ? image : opaque(image))
                                : (type & 4 ? grayWithAlpha() : opaque(grayWithAlpha()));
    for (int low : {0, 255, 128}) {
      const PngFormat f{type, 16, false, ColourChunk::None, low};
      writeTestPng(dir / (f.name() + ".png"), im, f);
      EXPECT_EQ(readPng(dir / (f.name() + ".png")).rgba, im.rgba) << f.name();
    }
  }
  Image brighter = opaque(image);
  brighter.rgba[0] += 1;
  writeTestPng(dir / "a.png", brighter, {2, 16, false, ColourChunk::None, 0});
  EXPECT_EQ(readPng(dir / "a.png").rgba[0], brighter.rgba[0]);
  EXPECT_NE(readPng(dir / "a.png").rgba, opaque(image).rgba);
  fs::remove_all(dir);
}

// A file cut anywhere before its end (even only IEND missing) is refused, naming the file.
TEST(PngRead, TruncatedFileIsRefusedNamingIt) {
  const fs::path dir = scratch(), whole = dir / "whole.png", cut = dir / "cut.png";
  writeTestPng(whole, colourWithAlpha(), {6, 16, true, ColourChunk::Srgb, -1});
  const auto size = fs::file_size(whole);
  for (std::uintmax_t keep :
       {std::uintmax_t{4}, std::uintmax_t{8}, std::uintmax_t{40}, size / 2, size - 12, size - 1}) {
    fs::copy_file(whole, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, keep);
    const std::string e = readError(cut);
    EXPECT_NE(e.find(cut.string()), std::string::npos) << keep << " bytes: '" << e << "'";
  }
  EXPECT_EQ(readError(whole), "");
  fs::remove_all(dir);
}

// A header that promises more pixels than the limit (16384 x 16384: 1 GiB of RGBA), or more than
// the file can hold (8192 x 8192 in a few bytes), is refused before the pixels are allocated.
TEST(PngRead, HugeHeaderIsRefusedBeforeAllocating) {
  const fs::path dir = scratch();
  const std::vector<std::tuple<unsigned, unsigned, std::string>> headers{
      {16384, 16384, "is larger than the limit"},
      {8192, 8192, "truncated"},
      {16385, 16, "exceeds user limit"},
      {100000, 1, "exceeds user limit"}};
  for (const auto& [w, h, why] : headers) {
    const fs::path f = dir / ("huge" + std::to_string(w) + ".png");
    writeHeaderOnly(f, w, h);
    const long before = peakRssKiB();
    const auto t0 = std::chrono::steady_clock::now();
    const std::string e = readError(f);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_NE(e.find(f.string()), std::string::npos) << e;
    EXPECT_NE(e.find(why), std::string::npos) << e;
    EXPECT_LT(peakRssKiB() - before, 32 * 1024) << w << "x" << h << ": " << e;
    EXPECT_LT(s, 0.5) << w << "x" << h;
  }
  fs::remove_all(dir);
}

// A chunk whose declared length runs past the end of the file is refused before libpng sees
// it: libpng allocated a zTXt chunk's 1.7 GB length for a 106-byte file (the PNG fuzzer's
// finding, kept as the seed fuzz/png_seeds/ztxt_length_beyond_the_file.png).
TEST(PngRead, ChunkLongerThanTheFileIsRefusedBeforeAllocating) {
  const fs::path f =
      fs::path(EFGSIM_SOURCE_DIR) / "fuzz" / "png_seeds" / "ztxt_length_beyond_the_file.png";
  ASSERT_EQ(fs::file_size(f), 106u);
  const long before = peakRssKiB();
  const std::string e = readError(f);
  EXPECT_NE(e.find(f.string()), std::string::npos) << e;
  EXPECT_NE(e.find("the chunk 'zTXt' at byte 54 claims 1732332865 bytes"), std::string::npos) << e;
  EXPECT_LT(peakRssKiB() - before, 32 * 1024) << e;
}

// Not a PNG: an empty file, text, a directory, a device; each named in the message.
TEST(PngRead, NonPngIsRefusedNamingIt) {
  const fs::path dir = scratch();
  std::ofstream(dir / "empty.png").close();
  std::ofstream(dir / "text.png") << "this is not a PNG file, only text\n";
  for (const fs::path& f :
       {dir / "empty.png", dir / "text.png", dir, fs::path("/dev/zero"), dir / "absent.png"}) {
    const std::string e = readError(f);
    EXPECT_NE(e.find(f.string()), std::string::npos) << f << ": '" << e << "'";
  }
  fs::remove_all(dir);
}
