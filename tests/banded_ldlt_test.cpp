#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <random>
#include <vector>

#include "engine/banded_ldlt.hpp"

using namespace efgsim;

// A tridiagonal SPD matrix that also stores explicit zeros far from the diagonal (assembly
// leaves such entries where shape functions vanish). The band is that of the nonzeros, and
// the stored zeros must not be written outside it: the assert-enabled sanitizer build aborted
// here before the fix (docs/reliability.md).
TEST(BandedLdlt, StoredZerosOutsideTheBandAreIgnored) {
  const int n = 8;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 4.0 + i);
    if (i + 1 < n) {
      t.emplace_back(i + 1, i, -1.0);
      t.emplace_back(i, i + 1, -1.0);
    }
  }
  t.emplace_back(n - 1, 0, 0.0);
  t.emplace_back(0, n - 1, 0.0);
  t.emplace_back(5, 1, 0.0);
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  ASSERT_GT(A.nonZeros(), 3 * n - 2);  // the zeros are stored
  BandedLdlt f;
  ASSERT_TRUE(f.factor(A));
  EXPECT_EQ(f.halfBandwidth(), 1);
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, 1.0, 2.0), x = b;
  f.solveInPlace(x);
  const Eigen::VectorXd ref = Eigen::MatrixXd(A).ldlt().solve(b);
  EXPECT_LT((x - ref).norm(), 1e-14 * ref.norm());
}

namespace {

// A random SPD matrix of half-bandwidth b: diagonally dominant, random entries in the band.
Eigen::SparseMatrix<double> randomBand(int n, int b, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0 * b + 1.0 + std::abs(u(rng)));
    for (int j = std::max(0, i - b); j < i; ++j) {
      const double v = u(rng);
      t.emplace_back(i, j, v);
      t.emplace_back(j, i, v);
    }
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

}  // namespace

// The solve's two-columns-at-a-time sweeps (issue 20) against a dense LDL^T, for every size
// and bandwidth up to a full band (odd and even sizes leave a last single column), b = 0
// (diagonal) included.
TEST(BandedLdlt, SolveMatchesDenseForEverySizeAndBandwidth) {
  std::mt19937 rng(7);
  for (int n = 1; n <= 13; ++n)
    for (int b = 0; b < n; ++b) {
      const Eigen::SparseMatrix<double> A = randomBand(n, b, rng);
      BandedLdlt f;
      ASSERT_TRUE(f.factor(A));
      const Eigen::VectorXd rhs = Eigen::VectorXd::Random(n);
      Eigen::VectorXd x = rhs;
      f.solveInPlace(x);
      const Eigen::VectorXd ref = Eigen::MatrixXd(A).ldlt().solve(rhs);
      EXPECT_LT((x - ref).norm(), 1e-13 * ref.norm()) << "n " << n << " b " << b;
    }
}

// Solving one block of a block-diagonal matrix touches only that block and solves it.
TEST(BandedLdlt, BlockSolveTouchesOnlyItsBlock) {
  std::mt19937 rng(11);
  for (int lo = 0; lo <= 3; ++lo)
    for (int size = 1; size <= 6; ++size) {
      const int hi = lo + size, n = hi + 2, b = 2;
      Eigen::SparseMatrix<double> A = randomBand(n, b, rng);
      // Cut the couplings across lo and hi: A becomes block diagonal.
      for (int k = 0; k < A.outerSize(); ++k)
        for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it)
          if ((it.row() < lo) != (it.col() < lo) || (it.row() < hi) != (it.col() < hi))
            it.valueRef() = 0.0;
      BandedLdlt f;
      ASSERT_TRUE(f.factor(A));
      Eigen::VectorXd x = Eigen::VectorXd::Constant(n, 99.0);
      const Eigen::VectorXd rhs = Eigen::VectorXd::Random(size);
      x.segment(lo, size) = rhs;
      f.solveInPlace(x, lo, hi);
      const Eigen::MatrixXd block = Eigen::MatrixXd(A).block(lo, lo, size, size);
      const Eigen::VectorXd ref = block.ldlt().solve(rhs);
      EXPECT_LT((x.segment(lo, size) - ref).norm(), 1e-13 * ref.norm()) << lo << " " << size;
      for (int i = 0; i < n; ++i) {
        if (i < lo || i >= hi) {
          EXPECT_EQ(x[i], 99.0) << "entry " << i;
        }
      }
    }
}

// Blocks of different sizes and bandwidths on one diagonal (beams that share no mass): the
// sweeps skip the zeros the widest block's band covers in the others (the envelope), and the
// solution is still the dense one, for the whole matrix and for each block alone.
TEST(BandedLdlt, BlocksOfDifferentBandwidthsSolveAsDense) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> size(1, 7);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Eigen::Triplet<double>> t;
    std::vector<std::pair<int, int>> blocks;
    int n = 0;
    for (int k = 0; k < 4; ++k) {
      const int s = size(rng), b = std::uniform_int_distribution<int>(0, s - 1)(rng);
      const Eigen::SparseMatrix<double> B = randomBand(s, b, rng);
      for (int c = 0; c < B.outerSize(); ++c)
        for (Eigen::SparseMatrix<double>::InnerIterator it(B, c); it; ++it)
          t.emplace_back(n + it.row(), n + it.col(), it.value());
      blocks.emplace_back(n, n + s);
      n += s;
    }
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(t.begin(), t.end());
    BandedLdlt f;
    ASSERT_TRUE(f.factor(A));
    const Eigen::MatrixXd dense(A);
    const Eigen::VectorXd rhs = Eigen::VectorXd::Random(n);
    Eigen::VectorXd x = rhs;
    f.solveInPlace(x);
    const Eigen::VectorXd ref = dense.ldlt().solve(rhs);
    EXPECT_LT((x - ref).norm(), 1e-13 * ref.norm()) << "trial " << trial;
    for (auto [lo, hi] : blocks) {
      Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
      y.segment(lo, hi - lo) = rhs.segment(lo, hi - lo);
      f.solveInPlace(y, lo, hi);
      const Eigen::VectorXd r =
          dense.block(lo, lo, hi - lo, hi - lo).ldlt().solve(rhs.segment(lo, hi - lo));
      EXPECT_LT((y.segment(lo, hi - lo) - r).norm(), 1e-13 * r.norm()) << "trial " << trial;
    }
  }
}
