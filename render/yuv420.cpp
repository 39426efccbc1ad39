#include "render/yuv420.hpp"

#include <algorithm>

namespace efgsim::render {
namespace {

// BT.601 limited range in 16-bit fixed point (values / 255 of the full-range weights):
//   Y  = 16  + ( 65.481 R + 128.553 G +  24.966 B) / 255
//   Cb = 128 + (-37.797 R -  74.203 G + 112.0   B) / 255
//   Cr = 128 + (112.0   R -  93.786 G -  18.214 B) / 255
// each weight times 2^16 / 255, rounded; the sums rounded to the nearest integer.
constexpr int kShift = 16;
constexpr int kHalf = 1 << (kShift - 1);
constexpr int kYR = 16829, kYG = 33039, kYB = 6416;    // 65.481, 128.553, 24.966
constexpr int kUR = -9714, kUG = -19070, kUB = 28784;  // -37.797, -74.203, 112.0
constexpr int kVR = 28784, kVG = -24103, kVB = -4681;  // 112.0, -93.786, -18.214

inline std::uint8_t luma(const std::uint8_t* p) {
  return static_cast<std::uint8_t>(16 + ((kYR * p[0] + kYG * p[1] + kYB * p[2] + kHalf) >> kShift));
}

}  // namespace

std::size_t yuv420Size(int w, int h) {
  const std::size_t cw = static_cast<std::size_t>((w + 1) / 2),
                    ch = static_cast<std::size_t>((h + 1) / 2);
  return static_cast<std::size_t>(w) * static_cast<std::size_t>(h) + 2 * cw * ch;
}

void rgbaToYuv420(const std::uint8_t* rgba, int w, int h, std::uint8_t* out) {
  const std::size_t row = static_cast<std::size_t>(w) * 4;
  const int cw = (w + 1) / 2, ch = (h + 1) / 2;
  std::uint8_t* Y = out;
  std::uint8_t* U = out + static_cast<std::size_t>(w) * h;
  std::uint8_t* V = U + static_cast<std::size_t>(cw) * ch;
  // Output row y is input row h - 1 - y.
  auto inputRow = [&](int y) { return rgba + static_cast<std::size_t>(h - 1 - y) * row; };
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* in = inputRow(y);
    std::uint8_t* o = Y + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) o[x] = luma(in + 4 * x);
  }
  for (int cy = 0; cy < ch; ++cy) {
    const std::uint8_t* r0 = inputRow(2 * cy);
    const std::uint8_t* r1 = inputRow(std::min(2 * cy + 1, h - 1));
    for (int cx = 0; cx < cw; ++cx) {
      const int x0 = 4 * (2 * cx), x1 = 4 * std::min(2 * cx + 1, w - 1);
      // Sums of the 2 x 2 block (4 times the mean): the weights absorb the factor 1/4.
      const int R = r0[x0] + r0[x1] + r1[x0] + r1[x1];
      const int G = r0[x0 + 1] + r0[x1 + 1] + r1[x0 + 1] + r1[x1 + 1];
      const int B = r0[x0 + 2] + r0[x1 + 2] + r1[x0 + 2] + r1[x1 + 2];
      const std::size_t k = static_cast<std::size_t>(cy) * cw + cx;
      // The sums of signed terms are in (-2^25, 2^25): add 128 first so that the shift rounds
      // a non-negative number.
      U[k] = static_cast<std::uint8_t>(
          ((128 << (kShift + 2)) + kUR * R + kUG * G + kUB * B + (kHalf << 2)) >> (kShift + 2));
      V[k] = static_cast<std::uint8_t>(
          ((128 << (kShift + 2)) + kVR * R + kVG * G + kVB * B + (kHalf << 2)) >> (kShift + 2));
    }
  }
}

}  // namespace efgsim::render
