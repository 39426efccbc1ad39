#pragma once
// Quartic spline weight of the MLS approximation (paper Eq. 12).
#include <cmath>

namespace efgsim {

struct WeightValue {
  double w = 0.0;       // w(d) [-]
  double dwdx = 0.0;    // dw/dx at the evaluation point x [1/length]
  double d2wdx2 = 0.0;  // d2w/dx2 [1/length^2]
};

// Eq. 12: w = 1 - 6 s^2 + 8 s^3 - 3 s^4 = (1 - s)^3 (1 + 3 s) for s = |x - x_i| / r < 1, else 0.
// dw/ds = -12 s (1 - s)^2, and ds/dx = sign(x - x_i) / r.
inline WeightValue quarticWeight(double x, double xi, double r) {
  const double d = x - xi;
  const double s = std::abs(d) / r;
  if (s >= 1.0) return {};
  const double oneMinus = 1.0 - s;
  WeightValue out;
  out.w = oneMinus * oneMinus * oneMinus * (1.0 + 3.0 * s);
  const double dwds = -12.0 * s * oneMinus * oneMinus;
  out.dwdx = (d >= 0.0 ? 1.0 : -1.0) * dwds / r;
  out.d2wdx2 = -12.0 * oneMinus * (1.0 - 3.0 * s) / (r * r);  // d2w/ds2 / r^2, even in d
  return out;
}

}  // namespace efgsim
