#include "engine/sincos.hpp"

#include <cmath>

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
constexpr double kRound = 0x1.8p52;  // (y + 1.5 2^52) - 1.5 2^52 rounds y to an integer
constexpr double kFastLimit = 1e5;

// Taylor series on |r| <= pi/4, in r^2 by Horner's rule: sin to r^17 and cos to r^18, whose
// truncation errors (pi/4)^19/19! and (pi/4)^20/20! are far below half an ulp.
inline double sinPoly(double r) {
  const double z = r * r;
  const double p =
      -1.0 / 6 +
      z * (1.0 / 120 +
           z * (-1.0 / 5040 + z * (1.0 / 362880 + z * (-1.0 / 39916800 +
                                                       z * (1.0 / 6227020800 +
                                                            z * (-1.0 / 1307674368000 +
                                                                 z * (1.0 / 355687428096000)))))));
  return z == 0.0 ? r : r + r * z * p;  // sin(-0) = -0
}

inline double cosPoly(double r) {
  const double z = r * r;
  const double p =
      1.0 / 24 +
      z * (-1.0 / 720 +
           z * (1.0 / 40320 +
                z * (-1.0 / 3628800 +
                     z * (1.0 / 479001600 +
                          z * (-1.0 / 87178291200 +
                               z * (1.0 / 20922789888000 + z * (-1.0 / 6402373705728000)))))));
  return 1.0 - 0.5 * z + z * z * p;
}

}  // namespace

// Two passes: the polynomial for every angle (one outside the fast range is reduced as 0, so
// that the loop has no branch and vectorizes), then libm for those outside it.
void sinCos(const double* __restrict x, int n, double* __restrict s, double* __restrict c) {
  int slow = 0;
  for (int i = 0; i < n; ++i) {
    const bool fast = std::abs(x[i]) <= kFastLimit;  // false for NaN
    slow |= !fast;
    const double xi = fast ? x[i] : 0.0;
    const double k = (xi * kTwoOverPi + kRound) - kRound;
    const double r = ((xi - k * kP1) - k * kP2) - k * kP3;
    const double sr = sinPoly(r), cr = cosPoly(r);
    // The quadrant q = k mod 4 as m = k - 4 round(k / 4) in {-2, -1, 0, 1, 2} (doubles only, so
    // that the loop vectorizes): (sin, cos) x = (sr, cr), (cr, -sr), (-sr, -cr), (-cr, sr) for
    // q = 0, 1, 2, 3, that is m = 0, 1, +-2, -1.
    const double m = k - 4.0 * (((0.25 * k) + kRound) - kRound);
    const bool odd = (m == 1.0) | (m == -1.0);
    const bool half = (m == 2.0) | (m == -2.0);
    const double a = odd ? cr : sr, b = odd ? sr : cr;
    s[i] = (half | (m == -1.0)) ? -a : a;
    c[i] = (half | (m == 1.0)) ? -b : b;
  }
  if (!slow) return;
  for (int i = 0; i < n; ++i)
    if (!(std::abs(x[i]) <= kFastLimit)) {
      s[i] = std::sin(x[i]);
      c[i] = std::cos(x[i]);
    }
}

}  // namespace efgsim
