#include "engine/sincos.hpp"

#include <cmath>
#include <cstring>

namespace efgsim {
namespace {

// Cody-Waite reduction: x = k pi/2 + r with |r| <= pi/4 (a hair more from rounding k). pi/2 is
// split into P1 + P2 + P3, P1 and P2 with 33 significant bits, so that k P1 and k P2 are exact
// for |k| < 2^20 and r keeps its relative accuracy even next to a multiple of pi/2; hence the
// limit |x| <= 1e5 of the fast path.
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
constexpr double kP1 = 0x1.921fb544p+0;
constexpr double kP2 = 0x1.0b4611a6p-34;
constexpr double kP3 = 0x1.3198a2e037073p-69;
// (y + 1.5 2^52) - 1.5 2^52 rounds y to an integer: needs IEEE round-to-nearest and no
// -ffast-math (which would fold it to y; the build sets neither, and the tests would catch it).
constexpr double kRound = 0x1.8p52;
constexpr double kFastLimit = 1e5;

// Two angles at a time in GCC/Clang vector types (an SSE2 register on x86-64, NEON on
// ARM, scalar code elsewhere), with selects instead of branches: element-wise operations only,
// so the results do not depend on the vector width.
using V = double __attribute__((vector_size(16)));
using Mask = long long __attribute__((vector_size(16)));  // -1 where true, 0 where false
constexpr int kLanes = 2;

// Polynomials on |r| <= pi/4 in z = r^2, by Horner's rule: sin r = r + r z P(z), cos r =
// 1 - z/2 + z^2 Q(z), P and Q of degree 5, the minimax ones for the relative error of sin and
// cos over the interval (a Remez exchange in 60-digit arithmetic,
// tools/scripts/sincos_minimax.py: 3.6e-18 and 5.6e-20 relative with exact coefficients).
// Rounded to double, their errors are 1.1e-17 and 1.1e-18 relative (measured by a reviewer on
// |r| <= pi/4), far below half an ulp (1.1e-16); the Taylor series needs two more terms each
// for the same (issue 20).
inline V sinPoly(V r) {
  const V z = r * r;
  const V p = -0x1.5555555555548p-3 +
              z * (0x1.111111110f7d0p-7 +
                   z * (-0x1.a01a019bfdee1p-13 +
                        z * (0x1.71de3567d2a1fp-19 +
                             z * (-0x1.ae5e5a9106770p-26 + z * 0x1.5d8fd186cf87ap-33))));
  return z == 0.0 ? r : r + r * z * p;  // sin(-0) = -0
}

inline V cosPoly(V r) {
  const V z = r * r;
  const V p = 0x1.555555555554bp-5 +
              z * (-0x1.6c16c16c14f91p-10 +
                   z * (0x1.a01a019c844d6p-16 +
                        z * (-0x1.27e4f7eac34b9p-22 +
                             z * (0x1.1ee9d7b3e3884p-29 + z * -0x1.8fa49980ba081p-37))));
  return 1.0 - 0.5 * z + z * z * p;
}

// sin and cos of the lanes of x; `fast` where |x| <= kFastLimit (the others come out as
// sin 0, cos 0 and are redone with libm).
inline void sinCos4(V x, V& s, V& c, Mask& fast) {
  const V ax = (V)((Mask)x & 0x7fffffffffffffffLL);
  fast = ax <= kFastLimit;  // false for NaN
  const V xi = fast ? x : V{};
  const V k = (xi * kTwoOverPi + kRound) - kRound;
  const V r = ((xi - k * kP1) - k * kP2) - k * kP3;
  const V sr = sinPoly(r), cr = cosPoly(r);
  // The quadrant q = k mod 4 as m = k - 4 round(k / 4) in {-2, -1, 0, 1, 2}: (sin, cos) x =
  // (sr, cr), (cr, -sr), (-sr, -cr), (-cr, sr) for q = 0, 1, 2, 3, that is m = 0, 1, +-2, -1.
  const V m = k - 4.0 * ((0.25 * k + kRound) - kRound);
  const Mask odd = (m == 1.0) | (m == -1.0), half = (m == 2.0) | (m == -2.0);
  const V a = odd ? cr : sr, b = odd ? sr : cr;
  s = (half | (m == -1.0)) ? -a : a;
  c = (half | (m == 1.0)) ? -b : b;
}

}  // namespace

void sinCos(const double* __restrict x, int n, double* __restrict s, double* __restrict c) {
  Mask slow{};
  int i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V xv, sv, cv;
    Mask fast;
    std::memcpy(&xv, x + i, sizeof xv);
    sinCos4(xv, sv, cv, fast);
    slow |= ~fast;
    std::memcpy(s + i, &sv, sizeof sv);
    std::memcpy(c + i, &cv, sizeof cv);
  }
  if (i < n) {  // the tail, in a padded block
    double xt[kLanes] = {}, st[kLanes], ct[kLanes];
    for (int l = 0; l < n - i; ++l) xt[l] = x[i + l];
    V xv, sv, cv;
    Mask fast;
    std::memcpy(&xv, xt, sizeof xv);
    sinCos4(xv, sv, cv, fast);
    slow |= ~fast;
    std::memcpy(st, &sv, sizeof sv);
    std::memcpy(ct, &cv, sizeof cv);
    for (int l = 0; l < n - i; ++l) s[i + l] = st[l], c[i + l] = ct[l];
  }
  bool any = false;
  for (int l = 0; l < kLanes; ++l) any = any || slow[l] != 0;
  if (!any) return;
  for (int j = 0; j < n; ++j)
    if (!(std::abs(x[j]) <= kFastLimit)) {
      s[j] = std::sin(x[j]);
      c[j] = std::cos(x[j]);
    }
}

}  // namespace efgsim
