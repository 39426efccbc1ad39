#include <gtest/gtest.h>

#include <cmath>

#include "engine/mls_shape.hpp"
#include "engine/modified_shape.hpp"

using namespace efgsim;

namespace {

std::vector<double> dense(const ShapeProvider& s, double x, bool derivative = false) {
  ShapeEval e;
  s.evaluate(x, e);
  std::vector<double> v(s.nodeCount(), 0.0);
  for (std::size_t k = 0; k < e.size(); ++k) v[e.index[k]] = derivative ? e.dN[k] : e.N[k];
  return v;
}

std::shared_ptr<MlsShape> mls(int n, double L, double r) {
  return std::make_shared<MlsShape>(MlsShape::regularNodes(n, L), r);
}

}  // namespace

// N*_i(x_1) = delta_i1 and N*_i(x_n) = delta_in: the end parameters are physical values.
TEST(ModifiedShape, KroneckerAtEnds) {
  for (double r : {1.2, 2.5, 5.0, 10.0}) {
    const auto s = ModifiedShape::atEnds(mls(11, 10.0, r));
    const auto a = dense(*s, 0.0), b = dense(*s, 10.0);
    for (int i = 0; i < 11; ++i) {
      EXPECT_NEAR(a[i], i == 0 ? 1.0 : 0.0, 1e-14) << "r = " << r << " i = " << i;
      EXPECT_NEAR(b[i], i == 10 ? 1.0 : 0.0, 1e-14) << "r = " << r << " i = " << i;
    }
  }
}

// Eq. 24: sum N*_i x_i^k = x^k for k = 0, 1, and the derivatives 0 and 1.
TEST(ModifiedShape, ReproducesConstantAndLinear) {
  const auto s = ModifiedShape::atEnds(mls(9, 20.0, 10.0));
  for (int k = 0; k <= 400; ++k) {
    const double x = 20.0 * k / 400;
    const auto n = dense(*s, x), d = dense(*s, x, true);
    double n0 = 0, n1 = 0, d0 = 0, d1 = 0;
    for (int i = 0; i < 9; ++i) {
      n0 += n[i];
      n1 += n[i] * s->nodePosition(i);
      d0 += d[i];
      d1 += d[i] * s->nodePosition(i);
    }
    EXPECT_NEAR(n0, 1.0, 1e-13);
    EXPECT_NEAR(n1, x, 1e-12);
    EXPECT_NEAR(d0, 0.0, 1e-13);
    EXPECT_NEAR(d1, 1.0, 1e-13);
  }
}

// The general construction with the two ends is literally Eq. 17-19.
TEST(ModifiedShape, EqualsEq17WithTwoEnds) {
  const auto base = mls(7, 6.0, 2.2);
  const auto s = ModifiedShape::atEnds(base);
  const int n = 7;
  const auto at1 = dense(*base, 0.0), atn = dense(*base, 6.0);
  const double W = at1[0] * atn[n - 1] - atn[0] * at1[n - 1];  // Eq. 19
  for (int k = 0; k <= 60; ++k) {
    const double x = 0.1 * k;
    const auto N = dense(*base, x), Ns = dense(*s, x);
    EXPECT_NEAR(Ns[0], (atn[n - 1] * N[0] - atn[0] * N[n - 1]) / W, 1e-14);
    EXPECT_NEAR(Ns[n - 1], (at1[0] * N[n - 1] - at1[n - 1] * N[0]) / W, 1e-14);
    for (int j = 1; j < n - 1; ++j) {
      const double Mj = (N[0] * (at1[n - 1] * atn[j] - atn[n - 1] * at1[j]) +
                         N[n - 1] * (atn[0] * at1[j] - at1[0] * atn[j])) /
                        W;  // Eq. 18
      EXPECT_NEAR(Ns[j], N[j] + Mj, 1e-14) << "x = " << x << " j = " << j;
    }
  }
}

TEST(ModifiedShape, DerivativesMatchFiniteDifferences) {
  const auto s = ModifiedShape::atEnds(mls(9, 4.0, 1.3));
  const double h = 1e-6;
  for (int k = 1; k < 80; ++k) {
    const double x = 4.0 * k / 80 + 1e-3;
    const auto d = dense(*s, x, true), p = dense(*s, x + h), m = dense(*s, x - h);
    for (int i = 0; i < 9; ++i)
      EXPECT_NEAR(d[i], (p[i] - m[i]) / (2 * h), 1e-6 * (1 + std::abs(d[i]))) << x << " " << i;
  }
}

TEST(ModifiedShape, SecondDerivativesMatchFiniteDifferences) {
  const auto s = ModifiedShape::atEnds(mls(9, 20.0, 10.0));
  const double h = 1e-5;
  for (int k = 1; k < 80; ++k) {
    const double x = 20.0 * k / 80 + 1e-3;
    ShapeEval e;
    s->evaluateSecond(x, e);
    const auto p = dense(*s, x + h, true), m = dense(*s, x - h, true);
    for (std::size_t j = 0; j < e.size(); ++j) {
      const int i = e.index[j];
      EXPECT_NEAR(e.d2N[j], (p[i] - m[i]) / (2 * h), 1e-6 * (1 + std::abs(e.d2N[j])))
          << x << " " << i;
    }
  }
}

// The last paragraph of Sec. 3: a physical value at an interior point x_k too.
TEST(ModifiedShape, KroneckerAtAnInteriorPoint) {
  const auto base = mls(11, 10.0, 3.0);
  std::vector<PhysicalPoint> pts{{0, 0.0}, {10, 10.0}};
  const double xk = 3.7;  // not a node: the nearest free node (x = 4) carries it
  const int k = ModifiedShape::addPoint(*base, pts, xk);
  EXPECT_EQ(k, 4);
  const ModifiedShape s(base, pts);
  for (double x : {0.0, xk, 10.0}) {
    const auto v = dense(s, x);
    const int expected = x == 0.0 ? 0 : x == 10.0 ? 10 : k;
    for (int i = 0; i < 11; ++i)
      EXPECT_NEAR(v[i], i == expected ? 1.0 : 0.0, 1e-13) << x << " " << i;
  }
  ASSERT_TRUE(s.physicalPoint(k).has_value());
  EXPECT_EQ(*s.physicalPoint(k), xk);
  EXPECT_FALSE(s.physicalPoint(5).has_value());
  // still a partition of unity reproducing x
  for (int q = 0; q <= 100; ++q) {
    const double x = 0.1 * q;
    const auto v = dense(s, x);
    double n0 = 0, n1 = 0;
    for (int i = 0; i < 11; ++i) {
      n0 += v[i];
      n1 += v[i] * s.parameterPoint(i);
    }
    EXPECT_NEAR(n0, 1.0, 1e-13);
    EXPECT_NEAR(n1, x, 1e-12);
  }
}
