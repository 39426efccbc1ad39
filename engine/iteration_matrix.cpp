// The linearisation of the equations of motion an implicit integrator needs
// (engine/generalized_alpha.hpp): S = M(q) + cK K(q) and the product M(q) x.
//
// Without translational joints d = P q with P a constant 0/w matrix (supports, pins, rollers:
// engine/parameter_classes.hpp), so K = P' K_full P is summed term by term from the beams'
// tangent triplets. A joint makes the slider point's rows of d depend on xi and the rail's
// parameters (Eq. 31-32); K = J(q)' K_full J(q) is then formed densely from J's columns
// (Dynamics::expandVelocity of each unit vector). The terms of the exact Jacobian that this
// leaves out are listed in docs/joint-dynamics.md ("The implicit step").
#include <Eigen/Dense>

#include "engine/dynamics.hpp"
#include "engine/strain_energy.hpp"

namespace efgsim {
namespace {

constexpr int kCols = TranslationalJoint::kRank;

// K_full at d: the beams' tangent of Eq. 39 (the linearised beam with solver.linear) and the
// penalty rows' alpha c c', dense.
void fullTangent(const Model& m, const Eigen::VectorXd& d, Eigen::MatrixXd& K) {
  K.setZero();
  strainTangent(m, d, m.solver.linear, K);
  for (const ConstraintRow& c : m.constraints)
    if (c.method == BoundaryMethod::Penalty)
      for (auto [i, v] : c.coeffs)
        for (auto [j, w] : c.coeffs) K(i, j) += c.penalty * v * w;
}

}  // namespace

TangentWorkspace Dynamics::tangentWorkspace() const {
  TangentWorkspace tw;
  const int full = model_->fullSize, n = size();
  tw.K = Eigen::MatrixXd::Zero(full, full);
  if (!joints_.empty()) {
    tw.J = tw.KJ = Eigen::MatrixXd::Zero(full, n);
    tw.W = Eigen::MatrixXd::Zero(n, kCols);
    tw.unit = Eigen::VectorXd::Zero(n);
    tw.column = Eigen::VectorXd::Zero(full);
  }
  return tw;
}

std::vector<char> Dynamics::rotationCoordinates() const {
  const Model& m = *model_;
  std::vector<char> rotation(static_cast<std::size_t>(m.freeSize), 0);
  for (int i = 0; i < m.fullSize; ++i)  // the parameters of a node are u, v, psi
    if (m.freeIndex[i] >= 0 && i % 3 == 2) rotation[static_cast<std::size_t>(m.freeIndex[i])] = 1;
  return rotation;
}

void Dynamics::iterationMatrix(const Eigen::VectorXd& q, double cK, Eigen::MatrixXd& S,
                               TangentWorkspace& tw, DynamicsWorkspace& ws) const {
  const Model& m = *model_;
  expand(q, ws.full, ws);
  fullTangent(m, ws.full, tw.K);
  S.setZero();
  // M0: the constant part (the drives' rows and columns are the identity in it).
  for (int k = 0; k < mass0_.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(mass0_, k); it; ++it)
      S(it.row(), it.col()) += it.value();
  auto isDriven = [&](int c) {
    for (const DriveTerm& d : drives_)
      if (d.k == c) return true;
    return false;
  };
  if (joints_.empty()) {
    // K = P' K_full P, summed; the drives' coordinates are prescribed (no stiffness term).
    for (int c = 0; c < m.fullSize; ++c) {
      const int j = m.freeIndex[c];
      if (j < 0) continue;
      const double wc = cK * m.freeScale[c];
      for (int r = 0; r < m.fullSize; ++r)
        if (const int i = m.freeIndex[r]; i >= 0) S(i, j) += wc * m.freeScale[r] * tw.K(r, c);
    }
    for (const DriveTerm& d : drives_) {
      S.row(d.k).setZero();
      S.col(d.k).setZero();
      S(d.k, d.k) = 1.0;
    }
    return;
  }
  // With joints: M(q) = M0 + sum_j U_j S_j U_j' (J6), K = J' K_full J densely.
  prepareMassColumns(ws);
  const DynamicsWorkspace& w = exact_ ? ws : frozen_;
  for (std::size_t k = 0; k < joints_.size(); ++k) {
    const auto W = w.U.middleCols(kCols * static_cast<int>(k), kCols);
    tw.W.noalias() = W * joints_[k].S();
    S.noalias() += tw.W * W.transpose();
  }
  for (int c = 0; c < size(); ++c) {
    tw.unit.setZero();
    if (!isDriven(c)) tw.unit[c] = 1.0;
    expandVelocity(tw.unit, tw.column, ws);
    tw.J.col(c) = tw.column;
  }
  tw.KJ.noalias() = tw.K * tw.J;
  S.noalias() += cK * tw.J.transpose() * tw.KJ;
  for (const auto& stop : stops_)
    if (stop && stop->side(q) != 0) S(stop->xi(), stop->xi()) += cK * stop->stiffness();
}

void Dynamics::massTimes(const Eigen::VectorXd& q, const Eigen::VectorXd& x, Eigen::VectorXd& y,
                         DynamicsWorkspace& ws) const {
  y.noalias() = mass0_ * x;
  if (joints_.empty()) return;
  expand(q, ws.full, ws);
  prepareMassColumns(ws);
  const DynamicsWorkspace& w = exact_ ? ws : frozen_;
  for (std::size_t k = 0; k < joints_.size(); ++k) {
    const auto U = w.U.middleCols(kCols * static_cast<int>(k), kCols);
    const Eigen::Matrix<double, kCols, 1> u = joints_[k].S() * (U.transpose() * x);
    y.noalias() += U * u;
  }
}

}  // namespace efgsim
