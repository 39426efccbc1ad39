#include "engine/banded_ldlt.hpp"

#include <algorithm>
#include <cmath>

namespace efgsim {

bool BandedLdlt::factor(const Eigen::SparseMatrix<double>& A) {
  n_ = static_cast<int>(A.rows());
  b_ = 0;
  for (int k = 0; k < A.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it)
      if (it.value() != 0.0)
        b_ = std::max<int>(b_, static_cast<int>(std::abs(it.row() - it.col())));
  // Dense lower band: a(i, j) for i - b <= j <= i, stored at band_(i, j - i + b). Stored
  // zeros are skipped as above: one farther from the diagonal than b would index outside the
  // band (found by the assert-enabled sanitizer build, docs/reliability.md).
  RowMatrix a = RowMatrix::Zero(n_, b_ + 1);
  for (int k = 0; k < A.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it) {
      const int i = static_cast<int>(std::max(it.row(), it.col()));
      const int j = static_cast<int>(std::min(it.row(), it.col()));
      if (it.row() >= it.col() && it.value() != 0.0)
        a(i, j - i + b_) = it.value();  // lower triangle
    }
  band_ = RowMatrix::Zero(n_, b_ + 1);
  d_ = Eigen::VectorXd::Zero(n_);
  double dmax = 0.0, dmin = INFINITY;
  // Row-oriented LDL^T restricted to the band: L(i,j) = (a(i,j) - sum_k L(i,k) D(k) L(j,k)) / D(j).
  for (int i = 0; i < n_; ++i) {
    const int j0 = std::max(0, i - b_);
    for (int j = j0; j <= i; ++j) {
      double s = a(i, j - i + b_);
      const int k0 = std::max(j0, j - b_);
      for (int k = k0; k < j; ++k) s -= band_(i, k - i + b_) * d_[k] * band_(j, k - j + b_);
      if (j < i) {
        band_(i, j - i + b_) = s / d_[j];
      } else {
        if (!(s > 0.0) || !std::isfinite(s)) return false;
        d_[i] = s;
        band_(i, b_) = 1.0;
        dmax = std::max(dmax, s);
        dmin = std::min(dmin, s);
      }
    }
  }
  pivotRatio_ = n_ > 0 ? dmin / dmax : 1.0;
  upper_ = RowMatrix::Zero(n_, b_ + 1);
  for (int i = 0; i < n_; ++i)
    for (int k = i; k <= std::min(n_ - 1, i + b_); ++k) upper_(i, k - i) = band_(k, i - k + b_);
  return true;
}

void BandedLdlt::solveInPlace(Eigen::Ref<Eigen::VectorXd> x) const {
  solveInPlace(x, 0, n_);
}

// Both triangular solves in column (axpy) form: once x_j is final, it is subtracted from every
// later (forward) or earlier (backward) entry it couples to. The updates of one column are
// independent, so they vectorize, where the row (dot product) form is one dependent chain of up
// to b additions per entry (the solve was a quarter of an RK4 step with a full band, issue 20).
// The forward sweep subtracts in the same order as the row form, so it is bit-identical to it;
// the backward one sums in the opposite order (a round-off difference).
void BandedLdlt::solveInPlace(Eigen::Ref<Eigen::VectorXd> xv, int lo, int hi) const {
  double* __restrict x = xv.data();
  const int w = b_ + 1;
  // L y = b, then z = D^-1 y: column j of L is row j of upper_ (L(j + m, j) at m).
  for (int j = lo; j < hi; ++j) {
    const double yj = x[j];
    const double* __restrict u = upper_.data() + static_cast<std::ptrdiff_t>(j) * w - j;
    const int iEnd = std::min(hi - 1, j + b_);
    for (int i = j + 1; i <= iEnd; ++i) x[i] -= u[i] * yj;
    x[j] = yj / d_[j];
  }
  // L^T x = z: row k of L (L(k, i) for i in [k - b, k)) is column k of L^T.
  for (int k = hi - 1; k > lo; --k) {
    const double xk = x[k];
    const double* __restrict l = band_.data() + static_cast<std::ptrdiff_t>(k) * w + b_ - k;
    for (int i = std::max(lo, k - b_); i < k; ++i) x[i] -= l[i] * xk;
  }
}

}  // namespace efgsim
