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

void BandedLdlt::solveInPlace(Eigen::Ref<Eigen::VectorXd> x, int lo, int hi) const {
  // L y = b
  for (int i = lo; i < hi; ++i) {
    double s = x[i];
    const double* l = band_.data() + static_cast<std::ptrdiff_t>(i) * (b_ + 1) + b_ - i;
    for (int k = std::max(lo, i - b_); k < i; ++k) s -= l[k] * x[k];
    x[i] = s;
  }
  // D z = y
  for (int i = lo; i < hi; ++i) x[i] /= d_[i];
  // L^T x = z
  for (int i = hi - 1; i >= lo; --i) {
    double s = x[i];
    const int kEnd = std::min(hi - 1, i + b_);
    const double* u = upper_.data() + static_cast<std::ptrdiff_t>(i) * (b_ + 1);
    for (int k = i + 1; k <= kEnd; ++k) s -= u[k - i] * x[k];
    x[i] = s;
  }
}

}  // namespace efgsim
