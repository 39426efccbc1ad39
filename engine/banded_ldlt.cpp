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
  findEnvelope(a);
  upper_ = RowMatrix::Zero(n_, b_ + 1);
  for (int i = 0; i < n_; ++i)
    for (int k = i; k <= std::min(n_ - 1, i + b_); ++k) upper_(i, k - i) = band_(k, i - k + b_);
  return true;
}

// Row i of A's lower band starts at its first nonzero; the factor fills in nothing before it
// (L(i, j) is a(i, j) minus products of L(i, k), k < j, all zero by induction). Taken as the
// smallest start of row i and every row below (a nondecreasing envelope, never narrower), so
// that two neighbouring columns or rows nest, as the two-at-a-time sweeps need.
void BandedLdlt::findEnvelope(const RowMatrix& a) {
  first_.assign(n_, 0);
  last_.assign(n_, 0);
  int start = n_;
  for (int i = n_ - 1; i >= 0; --i) {
    int f = i;
    for (int j = std::max(0, i - b_); j < i; ++j)
      if (a(i, j - i + b_) != 0.0) {
        f = j;
        break;
      }
    start = std::min(start, f);
    first_[i] = start;
  }
  for (int i = 0, j = 0; j < n_; ++j) {  // last_[j] = max { i : first_[i] <= j }
    while (i + 1 < n_ && first_[i + 1] <= j) ++i;
    last_[j] = std::max(i, j);
  }
}

void BandedLdlt::solveInPlace(Eigen::Ref<Eigen::VectorXd> x) const {
  solveInPlace(x, 0, n_);
}

// Both triangular solves in column (axpy) form: once x_j is final, it is subtracted from every
// later (forward) or earlier (backward) entry it couples to. The updates of one column are
// independent, so they vectorize, where the row (dot product) form is one dependent chain of up
// to b additions per entry (the solve was a quarter of an RK4 step with a full band, issue 20).
// Two columns go together, each entry loaded and stored once for both, subtracting in the same
// order as one column at a time. The forward sweep subtracts in the same order as the row form
// (bit-identical to it); the backward one in the opposite order (a round-off difference).
void BandedLdlt::solveInPlace(Eigen::Ref<Eigen::VectorXd> xv, int lo, int hi) const {
  double* __restrict x = xv.data();
  const std::ptrdiff_t w = b_ + 1;
  // L y = b, then z = D^-1 y: column j of L is row j of upper_ (L(i, j) at u_j[i]).
  auto column = [&](int j) { return upper_.data() + j * w - j; };
  int j = lo;
  for (; j + 1 < hi; j += 2) {
    const double* __restrict u0 = column(j), * __restrict u1 = column(j + 1);
    const int end0 = std::min(hi - 1, last_[j]), end1 = std::min(hi - 1, last_[j + 1]);
    const double y0 = x[j];
    const double y1 = end0 > j ? x[j + 1] - u0[j + 1] * y0 : x[j + 1];
    for (int i = j + 2; i <= end0; ++i) x[i] = (x[i] - u0[i] * y0) - u1[i] * y1;
    for (int i = std::max(j + 2, end0 + 1); i <= end1; ++i) x[i] -= u1[i] * y1;
    x[j] = y0 / d_[j];
    x[j + 1] = y1 / d_[j + 1];
  }
  if (j < hi) x[j] /= d_[j];  // the last, odd one: nothing below it
  // L^T x = z: row k of L (L(k, i) for i in [k - b, k)) is column k of L^T.
  auto row = [&](int k) { return band_.data() + k * w + b_ - k; };
  int k = hi - 1;
  for (; k - 1 > lo; k -= 2) {
    const double* __restrict l0 = row(k), * __restrict l1 = row(k - 1);
    const int start0 = std::max(lo, first_[k]), start1 = std::max(lo, first_[k - 1]);
    const double x0 = x[k];
    const double x1 = start0 < k ? x[k - 1] - l0[k - 1] * x0 : x[k - 1];
    x[k - 1] = x1;
    for (int i = start0; i < k - 1; ++i) x[i] = (x[i] - l0[i] * x0) - l1[i] * x1;
    for (int i = start1; i < std::min(start0, k - 1); ++i) x[i] -= l1[i] * x1;
  }
  if (k == lo + 1 && first_[k] <= lo) x[lo] -= row(k)[lo] * x[k];  // a last, odd one
}

}  // namespace efgsim
