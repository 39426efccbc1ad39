#include <gtest/gtest.h>

#include "engine/fem_shape.hpp"

using namespace efgsim;

TEST(FemShape, InterpolatesNodesAndReproducesLinear) {
  const FemShape s({0.0, 0.7, 2.0, 2.5, 4.0});
  ShapeEval e;
  for (int i = 0; i < 5; ++i) {
    s.evaluate(s.nodePosition(i), e);
    for (std::size_t k = 0; k < e.size(); ++k)
      EXPECT_NEAR(e.N[k], e.index[k] == i ? 1.0 : 0.0, 1e-15);
    EXPECT_EQ(*s.physicalPoint(i), s.nodePosition(i));
  }
  for (int q = 0; q <= 40; ++q) {
    const double x = 0.1 * q;
    s.evaluate(x, e);
    double n0 = 0, n1 = 0, d1 = 0;
    for (std::size_t k = 0; k < e.size(); ++k) {
      n0 += e.N[k];
      n1 += e.N[k] * s.nodePosition(e.index[k]);
      d1 += e.dN[k] * s.nodePosition(e.index[k]);
    }
    EXPECT_NEAR(n0, 1.0, 1e-15);
    EXPECT_NEAR(n1, x, 1e-14);
    EXPECT_NEAR(d1, 1.0, 1e-14);
  }
}
