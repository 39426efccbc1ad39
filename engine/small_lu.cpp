#include "engine/small_lu.hpp"

#include <cmath>
#include <utility>

namespace efgsim {
namespace {

// Doolittle elimination by columns on a row-major n x n array: for each k, the pivot row
// swapped up, the multipliers l_ik = a_ik / a_kk stored in place, and the trailing block
// updated a_ij -= l_ik a_kj.
void factorRows(double* a, int n, int* perm) {
  for (int k = 0; k < n; ++k) perm[k] = k;
  for (int k = 0; k < n; ++k) {
    // Branch-free: the pivot's row by selects, and swapped even with itself (which way the
    // comparisons go depends on the data, and mispredicted branches cost more than the swap).
    int p = k;
    double big = std::abs(a[k * n + k]);
    for (int i = k + 1; i < n; ++i) {
      const double v = std::abs(a[i * n + k]);
      p = v > big ? i : p;
      big = v > big ? v : big;
    }
    for (int j = 0; j < n; ++j) {
      const double t = a[k * n + j];
      a[k * n + j] = a[p * n + j];
      a[p * n + j] = t;
    }
    std::swap(perm[k], perm[p]);
    const double pivot = a[k * n + k];
    for (int i = k + 1; i < n; ++i) {
      const double l = a[i * n + k] / pivot;
      a[i * n + k] = l;
      for (int j = k + 1; j < n; ++j) a[i * n + j] -= l * a[k * n + j];
    }
  }
}

// P A x = P b: x = P b, then L z = x forward and U x = z backward, in place.
void solveRows(const double* a, int n, const int* perm, const double* b, double* x) {
  for (int k = 0; k < n; ++k) x[k] = b[perm[k]];
  for (int i = 1; i < n; ++i)
    for (int k = 0; k < i; ++k) x[i] -= a[i * n + k] * x[k];
  for (int i = n - 1; i >= 0; --i) {
    for (int k = i + 1; k < n; ++k) x[i] -= a[i * n + k] * x[k];
    x[i] /= a[i * n + i];
  }
}

}  // namespace

SmallLu::SmallLu(int n)
    : n_(n), lu_(static_cast<std::size_t>(n) * n), perm_(static_cast<std::size_t>(n)) {}

void SmallLu::factor(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) lu_[i * n_ + j] = A(i, j);
  factorRows(lu_.data(), n_, perm_.data());
}

void SmallLu::solve(const Eigen::Ref<const Eigen::VectorXd>& b,
                    Eigen::Ref<Eigen::VectorXd> x) const {
  solveRows(lu_.data(), n_, perm_.data(), b.data(), x.data());
}

}  // namespace efgsim
