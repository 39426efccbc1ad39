#pragma once
// Gauss-Legendre quadrature on [-1, 1] and its mapping onto background cells.
#include <vector>

namespace efgsim {

struct GaussRule {
  std::vector<double> xi;      // abscissae on [-1, 1]
  std::vector<double> weight;  // weights, summing to 2
};

inline constexpr int kMinGaussPoints = 1;
inline constexpr int kMaxGaussPoints = 7;

// The n-point Gauss-Legendre rule (exact for polynomials of degree 2n-1), 1 <= n <= 7.
// Abscissae are roots of P_n found by Newton's method to round-off.
GaussRule gaussLegendre(int n);

}  // namespace efgsim
