#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "engine/sincos.hpp"

using namespace efgsim;

namespace {

// Distance in units in the last place between two finite doubles (ordered as integers).
std::int64_t ulps(double a, double b) {
  auto key = [](double x) {
    std::int64_t i;
    std::memcpy(&i, &x, sizeof i);
    return i < 0 ? std::numeric_limits<std::int64_t>::min() - i : i;
  };
  const std::int64_t d = key(a) - key(b);
  return d < 0 ? -d : d;
}

// The largest distance from libm's sin and cos over x.
std::int64_t worstUlps(const std::vector<double>& x) {
  std::vector<double> s(x.size()), c(x.size());
  sinCos(x.data(), static_cast<int>(x.size()), s.data(), c.data());
  std::int64_t worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    worst = std::max({worst, ulps(s[i], std::sin(x[i])), ulps(c[i], std::cos(x[i]))});
  return worst;
}

}  // namespace

// libm's results are within an ulp of the exact ones; the batch within two ulps of libm's
// (measured: 2 at most, and equal to libm in about three quarters of the cases).
TEST(SinCos, WithinTwoUlpsOfLibmFromTinyAnglesToTheFastLimit) {
  std::mt19937_64 rng(20261218);
  for (const double range : {1e-300, 1e-8, 0.5, 3.2, 40.0, 1e3, 1e5}) {
    std::uniform_real_distribution<double> u(-range, range);
    std::vector<double> x(200000);
    for (double& v : x) v = u(rng);
    EXPECT_LE(worstUlps(x), 2) << "|x| up to " << range;
  }
}

// Next to a multiple of pi/2 the reduced angle is tiny: the three-part reduction keeps its
// relative accuracy there (a one-part one loses all of it).
TEST(SinCos, AccurateNextToMultiplesOfHalfPi) {
  std::vector<double> x;
  for (int k = -60000; k <= 60000; k += 7) {
    const double m = k * 1.5707963267948966;
    x.insert(x.end(), {std::nextafter(m, -INFINITY), m, std::nextafter(m, INFINITY)});
  }
  EXPECT_LE(worstUlps(x), 2);
}

TEST(SinCos, SignedZeroLargeAndNonFiniteAnglesAreLibms) {
  const std::vector<double> x{0.0,   -0.0,  1e5,      -1e5,      1e5 + 1.0,
                              1e300, -7e22, INFINITY, -INFINITY, NAN};
  std::vector<double> s(x.size()), c(x.size());
  sinCos(x.data(), static_cast<int>(x.size()), s.data(), c.data());
  EXPECT_TRUE(std::signbit(s[1]) && s[1] == 0.0);
  EXPECT_FALSE(std::signbit(s[0]));
  EXPECT_EQ(c[0], 1.0);
  for (std::size_t i = 4; i < 7; ++i) {
    EXPECT_EQ(s[i], std::sin(x[i])) << x[i];
    EXPECT_EQ(c[i], std::cos(x[i])) << x[i];
  }
  EXPECT_LE(ulps(s[2], std::sin(x[2])), 2);
  EXPECT_LE(ulps(c[3], std::cos(x[3])), 2);
  for (std::size_t i = 7; i < x.size(); ++i) EXPECT_TRUE(std::isnan(s[i]) && std::isnan(c[i]));
}

// An odd count whose last angle, in the padded tail block, is one for libm: the tail is redone
// like any other element, and the fast ones before it are kept.
TEST(SinCos, TailWithALibmAngleIsRedone) {
  for (const double last : std::vector<double>{NAN, 3e5, -INFINITY}) {
    const std::vector<double> x{0.25, -1.5, 7.0, 100.0, last};
    std::vector<double> s(x.size()), c(x.size());
    sinCos(x.data(), static_cast<int>(x.size()), s.data(), c.data());
    for (std::size_t i = 0; i + 1 < x.size(); ++i) {
      EXPECT_LE(ulps(s[i], std::sin(x[i])), 2) << x[i];
      EXPECT_LE(ulps(c[i], std::cos(x[i])), 2) << x[i];
    }
    if (std::isnan(std::sin(last))) {
      EXPECT_TRUE(std::isnan(s.back()) && std::isnan(c.back()));
    } else {
      EXPECT_EQ(s.back(), std::sin(last));
      EXPECT_EQ(c.back(), std::cos(last));
    }
  }
}
