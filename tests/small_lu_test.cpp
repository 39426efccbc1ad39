#include "engine/small_lu.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

using namespace efgsim;

// Against Eigen's partial-pivoting LU for sizes 1..12, on random matrices and on ones whose
// leading entries are zero or tiny (the pivoting must swap: without it the first step
// divides by zero or loses every digit).
TEST(SmallLu, SolvesAsEigensPartialPivotingLu) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 1; n <= 12; ++n)
    for (int kind = 0; kind < 3; ++kind) {
      Eigen::MatrixXd A(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) A(i, j) = u(rng);
      if (kind == 1 && n == 1) continue;  // a zero 1 x 1 is singular
      if (kind == 1) A(0, 0) = 0.0;
      if (kind == 2) A.col(0).head(n - 1) *= 1e-14;
      const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
      SmallLu lu(n);
      lu.factor(A);
      Eigen::VectorXd x(n);
      lu.solve(b, x);
      const Eigen::VectorXd ref = A.partialPivLu().solve(b);
      const double cond = A.norm() * A.inverse().norm();
      EXPECT_LT((x - ref).norm(), 1e-15 * cond * ref.norm()) << "n " << n << " kind " << kind;
      EXPECT_LT((A * x - b).norm(), 1e-14 * cond * b.norm()) << "n " << n << " kind " << kind;
    }
}

// A saddle-point matrix: symmetric, indefinite, with a zero diagonal block (the shape of the
// joints' earlier rank-5 capacitance, S^-1 + U' M0^-1 U), which an LU without pivoting cannot
// factor.
TEST(SmallLu, FactorsASaddlePointMatrix) {
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(5, 5);
  C.block(0, 0, 2, 2) << -1.0, 0.1, 0.1, -2.0;
  C.block(0, 2, 2, 2).setIdentity();
  C.block(2, 0, 2, 2).setIdentity();
  C(4, 4) = -0.5;
  SmallLu lu(5);
  lu.factor(C);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(5, 1.0, 3.0);
  Eigen::VectorXd x(5);
  lu.solve(b, x);
  EXPECT_LT((C * x - b).norm(), 1e-15 * b.norm() * 10);
}
