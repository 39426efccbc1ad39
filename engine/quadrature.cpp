#include "engine/quadrature.hpp"

#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace efgsim {

GaussRule gaussLegendre(int n) {
  if (n < kMinGaussPoints || n > kMaxGaussPoints)
    throw std::invalid_argument("Gauss-Legendre rule needs 1 to 7 points");
  GaussRule rule;
  rule.xi.resize(n);
  rule.weight.resize(n);
  // P_n(x) and P_n'(x) by the three-term recurrence.
  auto legendre = [n](double x, double& dp) {
    double p0 = 1.0, p1 = x;
    for (int k = 2; k <= n; ++k) {
      const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    const double pn = (n == 1) ? x : p1;
    const double pnm1 = (n == 1) ? 1.0 : p0;
    dp = n * (x * pn - pnm1) / (x * x - 1.0);
    return pn;
  };
  for (int i = 0; i < n; ++i) {
    // Chebyshev-like initial guess, then Newton on P_n.
    double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double dp = 0.0;
    for (int iter = 0; iter < 100; ++iter) {
      const double dx = legendre(x, dp) / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    legendre(x, dp);         // the derivative at the converged root, for w = 2 / ((1 - x^2) P_n'^2)
    rule.xi[n - 1 - i] = x;  // ascending order
    rule.weight[n - 1 - i] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
  return rule;
}

}  // namespace efgsim
