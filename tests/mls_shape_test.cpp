#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/mls_shape.hpp"
#include "engine/weight.hpp"
#include "tests/test_support.hpp"

using namespace efgsim;

namespace {

// Dense sums over a sparse evaluation.
struct Sums {
  double n0 = 0, n1 = 0, d0 = 0, d1 = 0;  // sum N, sum N x_i, sum N', sum N' x_i
};
Sums sums(const ShapeProvider& s, double x) {
  ShapeEval e;
  s.evaluate(x, e);
  Sums out;
  for (std::size_t k = 0; k < e.size(); ++k) {
    const double xi = s.nodePosition(e.index[k]);
    out.n0 += e.N[k];
    out.n1 += e.N[k] * xi;
    out.d0 += e.dN[k];
    out.d1 += e.dN[k] * xi;
  }
  return out;
}

std::vector<double> irregularNodes(int n, double L, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<double> x = test::regularPoints(n, L);
  const double h = L / (n - 1);
  for (int i = 1; i + 1 < n; ++i) x[i] += jitter(rng) * h;
  return x;
}

}  // namespace

TEST(QuarticWeight, MatchesEq12AndIsSmoothAtTheSupportEdge) {
  const double r = 2.0;
  for (double d : {0.0, 0.3, 0.9, 1.5, 1.99}) {
    const double s = d / r;
    const double eq12 = 1 - 6 * s * s + 8 * s * s * s - 3 * s * s * s * s;
    EXPECT_NEAR(quarticWeight(d, 0.0, r).w, eq12, 1e-15);
  }
  EXPECT_EQ(quarticWeight(2.0, 0.0, r).w, 0.0);
  EXPECT_NEAR(quarticWeight(2.0 - 1e-9, 0.0, r).dwdx, 0.0, 1e-12);
  EXPECT_EQ(quarticWeight(0.0, 0.0, r).dwdx, 0.0);
}

// Eq. 20 with k = 0, 1: sum N_i = 1, sum N_i x_i = x, and the derivatives 0 and 1.
TEST(MlsShape, PartitionOfUnityAndLinearReproduction) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const MlsShape s(irregularNodes(13, 7.0, seed), 1.9);
    for (int k = 0; k <= 200; ++k) {
      const double x = 7.0 * k / 200;
      const Sums m = sums(s, x);
      EXPECT_NEAR(m.n0, 1.0, 1e-14) << x;
      EXPECT_NEAR(m.n1, x, 1e-13) << x;
      EXPECT_NEAR(m.d0, 0.0, 1e-13) << x;
      EXPECT_NEAR(m.d1, 1.0, 1e-13) << x;
    }
  }
}

// N(x) is not interpolating: N_i(x_j) != delta_ij (Eq. 1), which is why Sec. 3 exists.
TEST(MlsShape, IsNotInterpolatingAtNodes) {
  const MlsShape s(MlsShape::regularNodes(11, 10.0), 2.5);
  ShapeEval e;
  s.evaluate(0.0, e);
  ASSERT_EQ(e.index[0], 0);
  EXPECT_LT(e.N[0], 0.99);
}

// The analytic derivative (via (A^-1)' = -A^-1 A' A^-1) matches central differences.
TEST(MlsShape, DerivativesMatchFiniteDifferences) {
  const MlsShape s(irregularNodes(9, 4.0, 7), 1.3);
  const double h = 1e-6;
  ShapeEval e, ep, em;
  for (int k = 1; k < 100; ++k) {
    const double x = 4.0 * k / 100 + 1e-3;
    s.evaluate(x, e);
    s.evaluate(x + h, ep);
    s.evaluate(x - h, em);
    for (std::size_t j = 0; j < e.size(); ++j) {
      auto value = [&](const ShapeEval& v) {
        for (std::size_t q = 0; q < v.size(); ++q)
          if (v.index[q] == e.index[j]) return v.N[q];
        return 0.0;
      };
      const double fd = (value(ep) - value(em)) / (2 * h);
      EXPECT_NEAR(e.dN[j], fd, 1e-6 * (1.0 + std::abs(fd)))
          << "x = " << x << " node " << e.index[j];
    }
  }
}

// With regular spacing h, A(x) is singular at the nodes exactly when r <= h.
TEST(MlsShape, SingularSupportDetected) {
  const auto nodes = MlsShape::regularNodes(11, 10.0);  // h = 1
  EXPECT_TRUE(MlsShape::singularPoint(nodes, 1.0).has_value());
  EXPECT_TRUE(MlsShape::singularPoint(nodes, 0.6).has_value());
  EXPECT_FALSE(MlsShape::singularPoint(nodes, 1.0 + 1e-9).has_value());
  EXPECT_THROW(MlsShape(nodes, 1.0), std::invalid_argument);
  EXPECT_NO_THROW(MlsShape(nodes, 1.001));
  // One wide gap in otherwise dense nodes: singular in the gap although r > the mean spacing.
  const std::vector<double> gap{0.0, 0.5, 1.0, 1.5, 4.0, 4.5, 5.0};
  const auto x = MlsShape::singularPoint(gap, 1.2);
  ASSERT_TRUE(x.has_value());
  EXPECT_GT(*x, 1.5);
  EXPECT_LT(*x, 4.0);
}

// Barely above the singular limit the functions still reproduce linear fields.
TEST(MlsShape, SupportJustAboveSpacingStillReproducesLinear) {
  const MlsShape s(MlsShape::regularNodes(11, 10.0), 1.0 + 1e-6);
  for (int k = 0; k <= 100; ++k) {
    const double x = 0.1 * k;
    const Sums m = sums(s, x);
    EXPECT_NEAR(m.n0, 1.0, 1e-9);
    EXPECT_NEAR(m.n1, x, 1e-8);
  }
}

// Second derivatives (the rail curvature of a sliding joint) against differences of N'; the
// sums reproduce d2/dx2 of 1 and x, i.e. zero.
TEST(MlsShape, SecondDerivativesMatchFiniteDifferences) {
  const MlsShape s(irregularNodes(9, 4.0, 5), 1.4);
  const double h = 1e-5;
  ShapeEval e, ep, em;
  for (int k = 1; k < 60; ++k) {
    const double x = 4.0 * k / 60 + 1e-3;
    s.evaluateSecond(x, e);
    s.evaluate(x + h, ep);
    s.evaluate(x - h, em);
    double sum0 = 0.0, sum1 = 0.0;
    for (std::size_t j = 0; j < e.size(); ++j) {
      auto deriv = [&](const ShapeEval& v) {
        for (std::size_t q = 0; q < v.size(); ++q)
          if (v.index[q] == e.index[j]) return v.dN[q];
        return 0.0;
      };
      const double fd = (deriv(ep) - deriv(em)) / (2 * h);
      EXPECT_NEAR(e.d2N[j], fd, 1e-5 * (1.0 + std::abs(fd))) << x << " node " << e.index[j];
      sum0 += e.d2N[j];
      sum1 += e.d2N[j] * s.nodePosition(e.index[j]);
    }
    EXPECT_NEAR(sum0, 0.0, 1e-11);
    EXPECT_NEAR(sum1, 0.0, 1e-10);
  }
}
