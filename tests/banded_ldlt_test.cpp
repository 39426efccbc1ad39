#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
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
