#include "engine/static_stability.hpp"

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <vector>

namespace efgsim {

Eigen::SparseMatrix<double> nullSpaceBasis(const Eigen::SparseMatrix<double>& G, int n) {
  Eigen::MatrixXd A = Eigen::MatrixXd(G);  // m x n, m = the few constraint rows
  const Eigen::Index m = A.rows();
  const double gmax = m > 0 ? A.cwiseAbs().maxCoeff() : 0.0;
  std::vector<Eigen::Index> pivotCol;
  std::vector<bool> isPivot(static_cast<std::size_t>(n), false);
  for (Eigen::Index k = 0; k < m; ++k) {
    Eigen::Index i = 0, j = 0;
    const double p = A.bottomRows(m - k).cwiseAbs().maxCoeff(&i, &j);
    if (!(p > 1e-12 * gmax)) break;  // the remaining rows depend on the ones eliminated
    A.row(k).swap(A.row(k + i));
    A.row(k) /= A(k, j);
    for (Eigen::Index l = 0; l < m; ++l)
      if (l != k && A(l, j) != 0.0) A.row(l) -= A(l, j) * A.row(k);
    pivotCol.push_back(j);
    isPivot[static_cast<std::size_t>(j)] = true;
  }
  std::vector<int> column(static_cast<std::size_t>(n), -1);
  int nz = 0;
  std::vector<Eigen::Triplet<double>> trip;
  for (int j = 0; j < n; ++j)
    if (!isPivot[static_cast<std::size_t>(j)]) {
      column[static_cast<std::size_t>(j)] = nz;
      trip.emplace_back(j, nz++, 1.0);
    }
  // Row k now reads d_{pivotCol[k]} + sum_{j free} A(k, j) d_j = 0.
  for (std::size_t k = 0; k < pivotCol.size(); ++k)
    for (int j = 0; j < n; ++j) {
      const double a = A(static_cast<Eigen::Index>(k), j);
      if (!isPivot[static_cast<std::size_t>(j)] && a != 0.0)
        trip.emplace_back(static_cast<int>(pivotCol[k]), column[static_cast<std::size_t>(j)], -a);
    }
  Eigen::SparseMatrix<double> Z(n, nz);
  Z.setFromTriplets(trip.begin(), trip.end());
  return Z;
}

int negativePivots(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& G) {
  Eigen::SparseMatrix<double> reduced;
  if (G.rows() == 0) {
    reduced = K;
  } else {
    const Eigen::SparseMatrix<double> Z = nullSpaceBasis(G, static_cast<int>(K.rows()));
    reduced = Eigen::SparseMatrix<double>(Z.transpose()) * K * Z;
  }
  if (reduced.rows() == 0) return 0;
  // LDL^T without pivoting (after a fill-reducing symmetric ordering): D's signs are the
  // inertia whenever the factorisation exists, as in the FE codes' negative-pivot count.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(reduced);
  if (ldlt.info() != Eigen::Success) return -1;
  int negative = 0;
  for (double d : ldlt.vectorD()) {
    if (!std::isfinite(d) || d == 0.0) return -1;
    negative += d < 0.0;
  }
  return negative;
}

}  // namespace efgsim
