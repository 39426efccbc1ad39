#pragma once
// LU factorisation with partial pivoting, P A = L U, of a small dense matrix: the joints'
// capacitance (one row per joint, factored once per evaluation of M(q), J7 of
// docs/joint-dynamics.md; issue 20: Eigen's general LU spent more on its blocking and dispatch
// than on the few flops of a matrix this small). Plain loops; storage is allocated by the
// constructor only, so factor and solve allocate nothing. A zero pivot is not reported: it
// gives inf or NaN in the solution, as Eigen's PartialPivLU does (the capacitance is symmetric
// positive definite when M(q) is).
#include <Eigen/Core>
#include <vector>

namespace efgsim {

class SmallLu {
 public:
  SmallLu() = default;
  explicit SmallLu(int n);
  int size() const { return n_; }

  // Factors A (size() x size()); row k of U gets the largest remaining |entry| of column k.
  void factor(const Eigen::Ref<const Eigen::MatrixXd>& A);
  // x = A^-1 b (both of size(); x must not be b).
  void solve(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x) const;

 private:
  int n_ = 0;
  std::vector<double> lu_;  // row-major: L below the diagonal (unit diagonal implied), U above
  std::vector<int> perm_;   // row k of P A is row perm_[k] of A
};

}  // namespace efgsim
