#include "engine/banded_ldlt.hpp"

#include <algorithm>
#include <cmath>

namespace efgsim {
namespace {

// x[i] -= a[i] ya, then b, c, d in that order, for i in [from, to): the sweeps' updates by
// four, three, two or one columns. As parameters the restrict qualifiers tell the compiler
// that x overlaps none of the columns (on local pointers it checked at run time instead).
inline void subtract4(double* __restrict x, const double* __restrict a, const double* __restrict b,
                      const double* __restrict c, const double* __restrict d, const double* y,
                      int from, int to) {
  const double ya = y[0], yb = y[1], yc = y[2], yd = y[3];
  for (int i = from; i < to; ++i) x[i] = (((x[i] - a[i] * ya) - b[i] * yb) - c[i] * yc) - d[i] * yd;
}

inline void subtract3(double* __restrict x, const double* __restrict b, const double* __restrict c,
                      const double* __restrict d, const double* y, int from, int to) {
  const double yb = y[1], yc = y[2], yd = y[3];
  for (int i = from; i < to; ++i) x[i] = ((x[i] - b[i] * yb) - c[i] * yc) - d[i] * yd;
}

inline void subtract2(double* __restrict x, const double* __restrict a, const double* __restrict b,
                      double ya, double yb, int from, int to) {
  for (int i = from; i < to; ++i) x[i] = (x[i] - a[i] * ya) - b[i] * yb;
}

inline void subtract1(double* __restrict x, const double* __restrict a, double ya, int from,
                      int to) {
  for (int i = from; i < to; ++i) x[i] -= a[i] * ya;
}

}  // namespace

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
// Four columns go together (then two, then one), each entry loaded and stored once for all,
// subtracting in the same order as one column at a time. The forward sweep subtracts in the same
// order as the row form (bit-identical to it); the backward one in the opposite order (a round-off
// difference).
void BandedLdlt::solveInPlace(Eigen::Ref<Eigen::VectorXd> xv, int lo, int hi) const {
  double* __restrict x = xv.data();
  const std::ptrdiff_t w = b_ + 1;
  // L y = b, then z = D^-1 y: column j of L is row j of upper_ (L(i, j) at u_j[i]).
  auto column = [&](int j) { return upper_.data() + j * w - j; };
  int j = lo;
  for (; j + 3 < hi; j += 4) {  // four columns: first among themselves, then below
    const double* u[4] = {column(j), column(j + 1), column(j + 2), column(j + 3)};
    int end[4];
    double y[4];
    for (int c = 0; c < 4; ++c) end[c] = std::min(hi - 1, last_[j + c]);
    for (int m = 0; m < 4; ++m) {
      double v = x[j + m];
      for (int c = 0; c < m; ++c)
        if (j + m <= end[c]) v -= u[c][j + m] * y[c];
      y[m] = v;
    }
    const int from = j + 4;  // the envelope nests: end[0] <= end[1] <= end[2] <= end[3]
    subtract4(x, u[0], u[1], u[2], u[3], y, from, end[0] + 1);
    subtract3(x, u[1], u[2], u[3], y, std::max(from, end[0] + 1), end[1] + 1);
    subtract2(x, u[2], u[3], y[2], y[3], std::max(from, end[1] + 1), end[2] + 1);
    subtract1(x, u[3], y[3], std::max(from, end[2] + 1), end[3] + 1);
    for (int m = 0; m < 4; ++m) x[j + m] = y[m] / d_[j + m];
  }
  for (; j + 1 < hi; j += 2) {
    const double *u0 = column(j), *u1 = column(j + 1);
    const int end0 = std::min(hi - 1, last_[j]), end1 = std::min(hi - 1, last_[j + 1]);
    const double y0 = x[j];
    const double y1 = end0 > j ? x[j + 1] - u0[j + 1] * y0 : x[j + 1];
    subtract2(x, u0, u1, y0, y1, j + 2, end0 + 1);
    subtract1(x, u1, y1, std::max(j + 2, end0 + 1), end1 + 1);
    x[j] = y0 / d_[j];
    x[j + 1] = y1 / d_[j + 1];
  }
  if (j < hi) x[j] /= d_[j];  // the last, odd one: nothing below it
  // L^T x = z: row k of L (L(k, i) for i in [k - b, k)) is column k of L^T.
  auto row = [&](int k) { return band_.data() + k * w + b_ - k; };
  int k = hi - 1;
  for (; k - 3 > lo; k -= 4) {  // rows k .. k - 3: first among themselves, then to the left
    const double* l[4] = {row(k), row(k - 1), row(k - 2), row(k - 3)};
    int start[4];
    double y[4];
    for (int c = 0; c < 4; ++c) start[c] = std::max(lo, first_[k - c]);
    for (int m = 0; m < 4; ++m) {
      double v = x[k - m];
      for (int c = 0; c < m; ++c)
        if (start[c] <= k - m) v -= l[c][k - m] * y[c];
      y[m] = x[k - m] = v;
    }
    const int to = k - 3;  // start[0] >= start[1] >= start[2] >= start[3]
    subtract4(x, l[0], l[1], l[2], l[3], y, start[0], to);
    subtract3(x, l[1], l[2], l[3], y, start[1], std::min(start[0], to));
    subtract2(x, l[2], l[3], y[2], y[3], start[2], std::min(start[1], to));
    subtract1(x, l[3], y[3], start[3], std::min(start[2], to));
  }
  for (; k - 1 > lo; k -= 2) {
    const double *l0 = row(k), *l1 = row(k - 1);
    const int start0 = std::max(lo, first_[k]), start1 = std::max(lo, first_[k - 1]);
    const double x0 = x[k];
    const double x1 = start0 < k ? x[k - 1] - l0[k - 1] * x0 : x[k - 1];
    x[k - 1] = x1;
    subtract2(x, l0, l1, x0, x1, start0, k - 1);
    subtract1(x, l1, x1, start1, std::min(start0, k - 1));
  }
  if (k == lo + 1 && first_[k] <= lo) x[lo] -= row(k)[lo] * x[k];  // a last, odd one
}

}  // namespace efgsim
