#include "render/yuv420.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

using namespace efgsim::render;

namespace {

using Rgb = std::array<int, 3>;

// A w x h RGBA image, given top row first; stored bottom row first as OpenGL reads it.
std::vector<std::uint8_t> image(int w, int h, const std::vector<Rgb>& topFirst) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Rgb& c = topFirst[static_cast<std::size_t>(y) * w + x];
      std::uint8_t* p = rgba.data() + (static_cast<std::size_t>(h - 1 - y) * w + x) * 4;
      p[0] = static_cast<std::uint8_t>(c[0]), p[1] = static_cast<std::uint8_t>(c[1]);
      p[2] = static_cast<std::uint8_t>(c[2]), p[3] = 255;
    }
  return rgba;
}

std::vector<std::uint8_t> convert(int w, int h, const std::vector<Rgb>& topFirst) {
  std::vector<std::uint8_t> out(yuv420Size(w, h));
  rgbaToYuv420(image(w, h, topFirst).data(), w, h, out.data());
  return out;
}

}  // namespace

// BT.601 limited range (Y = 16 + (65.481 R + 128.553 G + 24.966 B) / 255, and Cb, Cr) for the
// primaries, white and black, rounded to the nearest level: ffmpeg's default for rgba ->
// yuv420p, what its own conversion gave before the frames were converted here.
TEST(Yuv420, PrimariesWhiteAndBlackAreBt601LimitedRange) {
  struct Case {
    Rgb rgb;
    int y, cb, cr;
  };
  for (const Case& c : {Case{{255, 255, 255}, 235, 128, 128}, Case{{0, 0, 0}, 16, 128, 128},
                        Case{{255, 0, 0}, 81, 90, 240}, Case{{0, 255, 0}, 145, 54, 34},
                        Case{{0, 0, 255}, 41, 240, 110}, Case{{128, 128, 128}, 126, 128, 128}}) {
    const auto out = convert(2, 2, std::vector<Rgb>(4, c.rgb));
    ASSERT_EQ(out.size(), 6u);
    for (int i = 0; i < 4; ++i)
      EXPECT_EQ(out[i], c.y) << c.rgb[0] << "," << c.rgb[1] << "," << c.rgb[2];
    EXPECT_EQ(out[4], c.cb) << c.rgb[0] << "," << c.rgb[1] << "," << c.rgb[2];
    EXPECT_EQ(out[5], c.cr) << c.rgb[0] << "," << c.rgb[1] << "," << c.rgb[2];
  }
}

// The planes are top row first (the input bottom row first), Y at full resolution, chroma the
// mean of each 2 x 2 block: half red and half black is red at half intensity,
// Cb = 128 - 37.797 / 2, Cr = 128 + 56.
TEST(Yuv420, RowsAreFlippedAndChromaIsTheBlockMean) {
  const Rgb red{255, 0, 0}, black{0, 0, 0}, white{255, 255, 255};
  const auto out = convert(4, 2,
                           {red, black, white, white,  //
                            black, red, white, white});
  ASSERT_EQ(out.size(), 8u + 2 + 2);
  EXPECT_EQ(std::vector<int>(out.begin(), out.begin() + 8),
            (std::vector<int>{81, 16, 235, 235, 16, 81, 235, 235}));
  EXPECT_EQ(out[8], 109);   // Cb of the left block
  EXPECT_EQ(out[9], 128);   // Cb of the white block
  EXPECT_EQ(out[10], 184);  // Cr of the left block
  EXPECT_EQ(out[11], 128);
}

// An odd size: chroma planes of ceil(w/2) x ceil(h/2), the last column and row repeated into
// their block (a 3 x 3 image whose last column and last row are blue).
TEST(Yuv420, OddSizesRepeatTheLastColumnAndRow) {
  const Rgb k{0, 0, 0}, b{0, 0, 255};
  const auto out = convert(3, 3,
                           {k, k, b,  //
                            k, k, b,  //
                            b, b, b});
  ASSERT_EQ(out.size(), 9u + 4 + 4);
  const std::uint8_t* cb = out.data() + 9;
  EXPECT_EQ(cb[0], 128);  // the black 2 x 2 block
  EXPECT_EQ(cb[1], 240);  // column 2 alone, repeated: blue
  EXPECT_EQ(cb[2], 240);  // row 2 alone, repeated: blue
  EXPECT_EQ(cb[3], 240);
}
