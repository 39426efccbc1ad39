#include <gtest/gtest.h>

#include <cmath>

#include "engine/quadrature.hpp"

using namespace efgsim;

// An n-point Gauss-Legendre rule integrates x^k exactly on [-1, 1] for k <= 2n - 1.
TEST(GaussLegendre, ExactForPolynomialsOfDegree2nMinus1) {
  for (int n = kMinGaussPoints; n <= kMaxGaussPoints; ++n) {
    const GaussRule r = gaussLegendre(n);
    ASSERT_EQ(static_cast<int>(r.xi.size()), n);
    for (int k = 0; k <= 2 * n - 1; ++k) {
      double sum = 0.0;
      for (int g = 0; g < n; ++g) sum += r.weight[g] * std::pow(r.xi[g], k);
      const double exact = (k % 2 == 0) ? 2.0 / (k + 1) : 0.0;
      EXPECT_NEAR(sum, exact, 1e-14) << "n = " << n << ", k = " << k;
    }
    // and not for degree 2n (the rule is not exact beyond its order)
    double sum = 0.0;
    for (int g = 0; g < n; ++g) sum += r.weight[g] * std::pow(r.xi[g], 2 * n);
    EXPECT_GT(std::abs(sum - 2.0 / (2 * n + 1)), 1e-6) << "n = " << n;
  }
}

TEST(GaussLegendre, RejectsUnsupportedPointCounts) {
  EXPECT_THROW(gaussLegendre(0), std::invalid_argument);
  EXPECT_THROW(gaussLegendre(8), std::invalid_argument);
}
