#include "engine/small_lu.hpp"

#include <cmath>
#include <utility>

namespace efgsim {
namespace {

// Doolittle elimination by columns on a row-major n x n array: for each k, the pivot row
// swapped up, the multipliers l_ik = a_ik / a_kk stored in place, and the trailing block
// updated a_ij -= l_ik a_kj. `Fixed` > 0 is n known at compile time (one joint: 5), which
// lets the compiler unroll the loops and keep the matrix in registers; 0 reads n at run time.
template <int Fixed>
void factorRows(double* a, int runtimeN, int* perm) {
  const int n = Fixed > 0 ? Fixed : runtimeN;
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
template <int Fixed>
void solveRows(const double* a, int runtimeN, const int* perm, const double* b, double* x) {
  const int n = Fixed > 0 ? Fixed : runtimeN;
  for (int k = 0; k < n; ++k) x[k] = b[perm[k]];
  for (int i = 1; i < n; ++i)
    for (int k = 0; k < i; ++k) x[i] -= a[i * n + k] * x[k];
  for (int i = n - 1; i >= 0; --i) {
    for (int k = i + 1; k < n; ++k) x[i] -= a[i * n + k] * x[k];
    x[i] /= a[i * n + i];
  }
}

constexpr int kOneJoint = 5;  // TranslationalJoint::kRank

}  // namespace

SmallLu::SmallLu(int n)
    : n_(n), lu_(static_cast<std::size_t>(n) * n), perm_(static_cast<std::size_t>(n)) {}

void SmallLu::factor(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) lu_[i * n_ + j] = A(i, j);
  if (n_ == kOneJoint)
    factorRows<kOneJoint>(lu_.data(), n_, perm_.data());
  else
    factorRows<0>(lu_.data(), n_, perm_.data());
}

void SmallLu::solve(const Eigen::Ref<const Eigen::VectorXd>& b,
                    Eigen::Ref<Eigen::VectorXd> x) const {
  if (n_ == kOneJoint)
    solveRows<kOneJoint>(lu_.data(), n_, perm_.data(), b.data(), x.data());
  else
    solveRows<0>(lu_.data(), n_, perm_.data(), b.data(), x.data());
}

}  // namespace efgsim
