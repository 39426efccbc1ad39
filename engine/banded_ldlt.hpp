#pragma once
// LDL^T factorisation of a symmetric positive definite band matrix, stored by diagonals.
// The consistent mass matrix is banded because shape functions have compact support; solving
// with the factor costs O(n b) and allocates nothing, and no inverse is ever formed.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace efgsim {

class BandedLdlt {
 public:
  BandedLdlt() = default;
  // Factors the symmetric matrix A from its lower triangle (the upper one is ignored).
  // Returns false if A is not positive definite (a zero or negative pivot).
  bool factor(const Eigen::SparseMatrix<double>& A);

  // x = A^-1 b, in place; no allocation.
  void solveInPlace(Eigen::Ref<Eigen::VectorXd> x) const;
  // The same for b zero outside [lo, hi) when A has no coupling between [lo, hi) and the rest
  // (a block of a block-diagonal matrix): the solution is zero outside too, and only the
  // block is touched.
  void solveInPlace(Eigen::Ref<Eigen::VectorXd> x, int lo, int hi) const;

  int size() const { return n_; }
  int halfBandwidth() const { return b_; }
  // Index of the smallest pivot relative to the largest (a conditioning hint).
  double pivotRatio() const { return pivotRatio_; }

 private:
  // L(i, j) for j in [i - b, i) at band_(i, b - (i - j)); D(i) in d_.
  int n_ = 0, b_ = 0;
  // The envelope inside the band: L(i, j) = 0 for j < first_[i] and for i > last_[j], both
  // nondecreasing (beams that share no mass make M block diagonal: the band of the widest
  // block covers the others' zeros, which the sweeps skip).
  std::vector<int> first_, last_;
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  void findEnvelope(const RowMatrix& a);  // first_, last_ from A's lower band
  RowMatrix band_;                        // n x (b + 1): row i holds L(i, i-b .. i)
  RowMatrix upper_;  // n x (b + 1): row i holds L(i .. i+b, i), for the L^T solve
  Eigen::VectorXd d_;
  double pivotRatio_ = 0.0;
};

}  // namespace efgsim
