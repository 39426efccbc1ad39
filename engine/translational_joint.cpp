#include "engine/translational_joint.hpp"

#include <algorithm>
#include <cmath>

namespace efgsim {

void railShape(const Beam& rail, double s, ShapeEval& e) {
  const double sc = std::clamp(s, 0.0, rail.length);
  rail.shape->evaluateSecond(sc, e);
  if (sc != s) {
    const double ds = s - sc;
    for (std::size_t k = 0; k < e.size(); ++k) {
      e.N[k] += ds * e.dN[k];
      e.d2N[k] = 0.0;
    }
  }
}

// The constant data of J6: the columns of M_full at the slider point (c = P' M_full E_k and
// m = E_k' M_full E_k), mu = m_xx, and the rail's block among the coordinates.
TranslationalJoint::TranslationalJoint(const Model& model, int index,
                                       const Eigen::SparseMatrix<double>& fullMass,
                                       const Eigen::SparseMatrix<double>& mass0)
    : model_(&model), index_(index) {
  const Joint& j = spec();
  for (auto [col, out] : {std::pair{j.uFull, &colU_}, std::pair{j.vFull, &colV_}})
    for (Eigen::SparseMatrix<double>::InnerIterator it(fullMass, col); it; ++it)
      if (it.value() != 0.0) out->emplace_back(static_cast<int>(it.row()), it.value());
  mkk_ << fullMass.coeff(j.uFull, j.uFull), fullMass.coeff(j.uFull, j.vFull),
      fullMass.coeff(j.vFull, j.uFull), fullMass.coeff(j.vFull, j.vFull);
  mu_ = mkk_(0, 0);
  const Beam& M = model.beams[j.slider];
  const Beam& N = model.beams[j.rail];
  X0_ = M.reference(j.sliderX);
  railStart_ = N.start;
  railAxis_ = Eigen::Vector2d(std::cos(N.phi0), std::sin(N.phi0));
  railLo_ = model.freeSize;
  railHi_ = 0;
  for (int i = N.offset; i < N.offset + N.params(); ++i)
    if (model.freeIndex[i] >= 0) {
      railLo_ = std::min(railLo_, model.freeIndex[i]);
      railHi_ = std::max(railHi_, model.freeIndex[i] + 1);
    }
  // Widen to a block of M0: pins couple the rail's mass to other beams'.
  for (int lo = -1, hi = -1; railLo_ < railHi_ && (lo != railLo_ || hi != railHi_);) {
    lo = railLo_;
    hi = railHi_;
    for (int c = lo; c < hi; ++c)
      for (Eigen::SparseMatrix<double>::InnerIterator it(mass0, c); it; ++it) {
        railLo_ = std::min(railLo_, static_cast<int>(it.row()));
        railHi_ = std::max(railHi_, static_cast<int>(it.row()) + 1);
      }
  }
}

JointKinematics TranslationalJoint::kinematics() const {
  JointKinematics k;
  const std::size_t capacity = model_->beams[spec().rail].shape->evaluationCapacity();
  k.rail.reserve(capacity);
  for (int c = 0; c < 2; ++c) {
    k.gIndex[c].reserve(capacity + 1);
    k.gValue[c].reserve(capacity + 1);
  }
  k.weights = Eigen::VectorXd::Zero(model_->beams[spec().rail].params() / 3);
  return k;
}

// J1: (u_k, v_k) = r_N(s) - X_M(x_B^M), r_N(s) = X_N(s) + sum_i N*_i(s) (u_i, v_i)^N, and with
// it the rail's tangent r_N' and curvature r_N'' at s for J3 and J4.
void TranslationalJoint::expand(const Eigen::VectorXd& q, Eigen::VectorXd& full,
                                JointKinematics& jk) const {
  const Joint& j = spec();
  const Beam& N = model_->beams[j.rail];
  jk.s = j.railX0 + q[j.xi];
  railShape(N, jk.s, jk.rail);
  Eigen::Vector2d r = railStart_ + jk.s * railAxis_;
  jk.tangent = railAxis_;
  jk.curvature.setZero();
  for (std::size_t e = 0; e < jk.rail.size(); ++e) {
    const Eigen::Vector2d di = full.segment<2>(N.offset + 3 * jk.rail.index[e]);
    r += jk.rail.N[e] * di;
    jk.tangent += jk.rail.dN[e] * di;
    jk.curvature += jk.rail.d2N[e] * di;
  }
  full[j.uFull] = r.x() - X0_.x();
  full[j.vFull] = r.y() - X0_.y();
}

// J3: (udot_k, vdot_k) = r_N'(s) xidot + sum_i N*_i(s) (udot_i, vdot_i)^N.
void TranslationalJoint::expandVelocity(const Eigen::VectorXd& qdot, Eigen::VectorXd& fullVel,
                                        const JointKinematics& jk) const {
  const Joint& j = spec();
  const Beam& N = model_->beams[j.rail];
  Eigen::Vector2d v = jk.tangent * qdot[j.xi];
  for (std::size_t e = 0; e < jk.rail.size(); ++e)
    v += jk.rail.N[e] * fullVel.segment<2>(N.offset + 3 * jk.rail.index[e]);
  fullVel[j.uFull] = v.x();
  fullVel[j.vFull] = v.y();
}

// J3 transposed: the force F_k on the slider point acts on xi through the tangent and on the
// rail's parameters through N*_i(s).
void TranslationalJoint::applyJT(const Eigen::VectorXd& F, Eigen::VectorXd& Q,
                                 const JointKinematics& jk) const {
  const Joint& j = spec();
  const Beam& N = model_->beams[j.rail];
  const Eigen::Vector2d Fk(F[j.uFull], F[j.vFull]);
  Q[j.xi] += jk.tangent.dot(Fk);  // the force along the rail drives xi
  for (std::size_t e = 0; e < jk.rail.size(); ++e) {
    const int i = N.offset + 3 * jk.rail.index[e];
    const int fu = model_->freeIndex[i], fv = model_->freeIndex[i + 1];
    if (fu >= 0) Q[fu] += model_->freeScale[i] * (jk.rail.N[e] * Fk.x());
    if (fv >= 0) Q[fv] += model_->freeScale[i + 1] * (jk.rail.N[e] * Fk.y());
  }
}

// J4: Jdot qdot lives on the slider rows, xidot^2 r_N'' + 2 xidot sum N*_i' (udot_i, vdot_i);
// J5 moves M_full Jdot qdot to the right-hand side.
void TranslationalJoint::subtractJdotForce(double xd, const Eigen::VectorXd& fullVel,
                                           const JointKinematics& jk, Eigen::VectorXd& y) const {
  const Beam& N = model_->beams[spec().rail];
  Eigen::Vector2d a = xd * xd * jk.curvature;
  for (std::size_t e = 0; e < jk.rail.size(); ++e)
    a += 2.0 * xd * jk.rail.dN[e] * fullVel.segment<2>(N.offset + 3 * jk.rail.index[e]);
  for (auto [i, v] : colU_) y[i] -= v * a.x();
  for (auto [i, v] : colV_) y[i] -= v * a.y();
}

void TranslationalJoint::constantColumns(Eigen::Ref<Eigen::MatrixXd> U) const {
  for (auto [col, c] : {std::pair{&colU_, 0}, std::pair{&colV_, 1}})
    for (auto [i, v] : *col)
      if (model_->freeIndex[i] >= 0) U(model_->freeIndex[i], c) += model_->freeScale[i] * v;
  U(xi(), 4) = 1.0;
}

void TranslationalJoint::keepRailInverse(const BandedLdlt& m0) {
  const Beam& N = model_->beams[spec().rail];
  const int B = railHi_ - railLo_, nodes = N.params() / 3;
  railInverse_[0].resize(0, 0);
  railInverse_[1].resize(0, 0);
  if (B <= 0 || static_cast<long>(B) * 2 * nodes > kRailInverseLimit) return;
  Eigen::VectorXd e(model_->freeSize);
  for (int c = 0; c < 2; ++c) {
    railInverse_[c] = Eigen::MatrixXd::Zero(B, nodes);
    for (int i = 0; i < nodes; ++i) {
      const int p = N.offset + 3 * i + c, f = model_->freeIndex[p];
      if (f < 0) continue;
      e.setZero();
      e[f] = model_->freeScale[p];
      m0.solveInPlace(e, railLo_, railHi_);
      railInverse_[c].col(i) = e.segment(railLo_, B);
    }
  }
}

// J6: g = G', the slider rows of J on (xi, rail): the tangent on xi, N*_i on the rail's u, v.
// M0 is block diagonal (beams share mass only through pins, xi sits alone on the diagonal),
// so only the rail's block and xi need solving: z = M0^-1 g by a solve on the block, or as
// sum_i N*_i M0^-1 e_i from the kept columns, one matrix-vector product over the support's
// nodes (the same up to round-off).
void TranslationalJoint::fillColumns(JointKinematics& jk, const BandedLdlt& m0,
                                     Eigen::Ref<Eigen::MatrixXd> U,
                                     Eigen::Ref<Eigen::MatrixXd> Z) const {
  const Joint& j = spec();
  const Beam& N = model_->beams[j.rail];
  for (int c = 0; c < 2; ++c) {
    auto col = U.col(kFirstG + c);
    col.setZero();
    jk.gIndex[c].assign(1, j.xi);
    jk.gValue[c].assign(1, jk.tangent[c]);
    for (std::size_t e = 0; e < jk.rail.size(); ++e) {
      const int i = N.offset + 3 * jk.rail.index[e] + c, f = model_->freeIndex[i];
      if (f < 0) continue;
      jk.gIndex[c].push_back(f);
      jk.gValue[c].push_back(model_->freeScale[i] * jk.rail.N[e]);
    }
    for (std::size_t e = 0; e < jk.gIndex[c].size(); ++e) col[jk.gIndex[c][e]] += jk.gValue[c][e];
  }
  const int B = railHi_ - railLo_;
  if (railInverse_[0].size() > 0 && jk.rail.size() > 0) {
    const auto [lo, hi] = std::minmax_element(jk.rail.index.begin(), jk.rail.index.end());
    jk.weightsFirst = *lo;
    jk.weightsCount = *hi - *lo + 1;
    jk.weights.head(jk.weightsCount).setZero();
    for (std::size_t e = 0; e < jk.rail.size(); ++e)
      jk.weights[jk.rail.index[e] - jk.weightsFirst] = jk.rail.N[e];
  }
  for (int c = 0; c < 2; ++c) {
    auto z = Z.col(kFirstG + c);
    if (railInverse_[c].size() > 0) {
      z.setZero();
      if (jk.rail.size() > 0)
        z.segment(railLo_, B).noalias() =
            railInverse_[c].middleCols(jk.weightsFirst, jk.weightsCount) *
            jk.weights.head(jk.weightsCount);
      z[j.xi] = jk.tangent[c];
    } else {
      z = U.col(kFirstG + c);
      if (B > 0) m0.solveInPlace(z, railLo_, railHi_);
    }
    z[j.xi] /= mu_;
  }
}

double TranslationalJoint::gDot(const JointKinematics& jk, int c,
                                const Eigen::Ref<const Eigen::VectorXd>& x) const {
  double sum = 0.0;
  for (std::size_t e = 0; e < jk.gIndex[c].size(); ++e) sum += jk.gValue[c][e] * x[jk.gIndex[c][e]];
  return sum;
}

// S^-1 = [[-m, I, 0], [I, 0, 0], [0, 0, -1/mu]] for the ordering (c, g, e_xi).
void TranslationalJoint::addInverseS(Eigen::Ref<Eigen::MatrixXd> C) const {
  C.block<2, 2>(0, 0) -= mkk_;
  C.block<2, 2>(0, 2) += Eigen::Matrix2d::Identity();
  C.block<2, 2>(2, 0) += Eigen::Matrix2d::Identity();
  C(4, 4) -= 1.0 / mu_;
}

// S = [[0 0 1 0 0] [0 0 0 1 0] [1 0 m_xx m_xy 0] [0 1 m_yx m_yy 0] [0 0 0 0 -mu]].
Eigen::Matrix<double, TranslationalJoint::kRank, TranslationalJoint::kRank> TranslationalJoint::S()
    const {
  Eigen::Matrix<double, kRank, kRank> S = Eigen::Matrix<double, kRank, kRank>::Zero();
  S.block<2, 2>(0, 2).setIdentity();
  S.block<2, 2>(2, 0).setIdentity();
  S.block<2, 2>(2, 2) = mkk_;
  S(4, 4) = -mu_;
  return S;
}

// Eq. 26 from both sides: beam M's own interpolation at x_B^M, beam N's field at s.
double TranslationalJoint::residual(const Eigen::VectorXd& q, const Eigen::VectorXd& full) const {
  const Joint& j = spec();
  const Beam& M = model_->beams[j.slider];
  const Beam& N = model_->beams[j.rail];
  const Eigen::Vector2d rM = M.reference(j.sliderX) + fieldAt(M, full, j.sliderX).head<2>();
  const double s = j.railX0 + q[j.xi];
  ShapeEval e;
  e.reserve(N.shape->evaluationCapacity());
  railShape(N, s, e);
  Eigen::Vector2d rN = N.reference(s);
  for (std::size_t i = 0; i < e.size(); ++i)
    rN += e.N[i] * full.segment<2>(N.offset + 3 * e.index[i]);
  return (rM - rN).norm();
}

}  // namespace efgsim
