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

// The constant data of J6/J7: the columns of M_full at the slider point (c = P' M_full E_k and
// m = E_k' M_full E_k), mu = m_xx, and the rail's block among the coordinates.
TranslationalJoint::TranslationalJoint(const Model& model, int index,
                                       const Eigen::SparseMatrix<double>& fullMass)
    : model_(&model), index_(index) {
  const Joint& j = spec();
  for (auto [col, out] : {std::pair{j.uFull, &colU_}, std::pair{j.vFull, &colV_}})
    for (Eigen::SparseMatrix<double>::InnerIterator it(fullMass, col); it; ++it)
      if (it.value() != 0.0) out->emplace_back(static_cast<int>(it.row()), it.value());
  mkk_ << fullMass.coeff(j.uFull, j.uFull), fullMass.coeff(j.uFull, j.vFull),
      fullMass.coeff(j.vFull, j.uFull), fullMass.coeff(j.vFull, j.vFull);
  mu_ = mkk_(0, 0);
  detM_ = mkk_(0, 0) * mkk_(1, 1) - mkk_(0, 1) * mkk_(1, 0);
  mInv_ << mkk_(1, 1) / detM_, -mkk_(0, 1) / detM_, -mkk_(1, 0) / detM_, mkk_(0, 0) / detM_;
  // c = P' M_full E_k, its rows merged where P maps several parameters to one coordinate.
  Eigen::MatrixXd cols = Eigen::MatrixXd::Zero(model.freeSize, 2);
  for (auto [col, k] : {std::pair{&colU_, 0}, std::pair{&colV_, 1}})
    for (auto [i, v] : *col)
      if (model.freeIndex[i] >= 0) cols(model.freeIndex[i], k) += model.freeScale[i] * v;
  for (int i = 0; i < model.freeSize; ++i)
    if (cols(i, 0) != 0.0 || cols(i, 1) != 0.0) c_.push_back({i, cols(i, 0), cols(i, 1)});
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
}

JointKinematics TranslationalJoint::kinematics() const {
  JointKinematics k;
  const std::size_t capacity = model_->beams[spec().rail].shape->evaluationCapacity();
  k.rail.reserve(capacity);
  for (int c = 0; c < 2; ++c) {
    k.gIndex[c].reserve(capacity);
    k.gValue[c].reserve(capacity);
  }
  k.weights = Eigen::VectorXd::Zero(2 * (model_->beams[spec().rail].params() / 3));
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
  for (const CEntry& e : c_) {
    U(e.row, 0) += e.cx;
    U(e.row, 1) += e.cy;
  }
  U(xi(), 4) = 1.0;
}

// J6: g_x, g_y = G', the slider rows of J on (xi, rail): the tangent on xi, N*_i on the rail's
// u, v.
void TranslationalJoint::fillColumns(const JointKinematics& jk,
                                     Eigen::Ref<Eigen::MatrixXd> U) const {
  const Beam& N = model_->beams[spec().rail];
  for (int c = 0; c < 2; ++c) {
    auto col = U.col(kFirstG + c);
    col.setZero();
    col[xi()] = jk.tangent[c];
    for (std::size_t e = 0; e < jk.rail.size(); ++e) {
      const int i = N.offset + 3 * jk.rail.index[e] + c, f = model_->freeIndex[i];
      if (f >= 0) col[f] += model_->freeScale[i] * jk.rail.N[e];
    }
  }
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

// J7: M1 = M0 - c m^-1 c'. c's rows are the slider beam's parameters that share mass with
// (u_k, v_k): M1 couples them among themselves (prepareSolve widens the rail's block over
// that), within M0's band for a slider point at a beam's end.
void TranslationalJoint::addCondensation(std::vector<Eigen::Triplet<double>>& entries) const {
  for (const CEntry& r : c_)
    for (const CEntry& s : c_) {
      const Eigen::Vector2d cr(r.cx, r.cy), cs(s.cx, s.cy);
      entries.emplace_back(r.row, s.row, -cr.dot(mInv_ * cs));
    }
}

void TranslationalJoint::prepareSolve(const Eigen::SparseMatrix<double>& mass1,
                                      const BandedLdlt& m1) {
  // Widen the rail's range to a block of M1: pins couple the rail's mass to other beams', and
  // the condensation couples c's rows (the slider beam's, which may be pinned to the rail).
  for (int lo = -1, hi = -1; railLo_ < railHi_ && (lo != railLo_ || hi != railHi_);) {
    lo = railLo_;
    hi = railHi_;
    for (int col = lo; col < hi; ++col)
      for (Eigen::SparseMatrix<double>::InnerIterator it(mass1, col); it; ++it) {
        railLo_ = std::min(railLo_, static_cast<int>(it.row()));
        railHi_ = std::max(railHi_, static_cast<int>(it.row()) + 1);
      }
  }
  const int n = model_->freeSize;
  cInverse_ = Eigen::MatrixXd::Zero(n, 2);
  for (const CEntry& e : c_) {
    cInverse_(e.row, 0) = e.cx;
    cInverse_(e.row, 1) = e.cy;
  }
  for (int c = 0; c < 2; ++c) m1.solveInPlace(cInverse_.col(c));
  const Beam& N = model_->beams[spec().rail];
  const int B = railHi_ - railLo_, nodes = N.params() / 3;
  railInverse_.resize(0, 0);
  if (B <= 0 || static_cast<long>(B) * 2 * nodes > kRailInverseLimit) return;
  railInverse_ = Eigen::MatrixXd::Zero(B, 2 * nodes);
  Eigen::VectorXd e(n);
  for (int i = 0; i < nodes; ++i)
    for (int c = 0; c < 2; ++c) {
      const int p = N.offset + 3 * i + c, f = model_->freeIndex[p];
      if (f < 0) continue;
      e.setZero();
      e[f] = model_->freeScale[p];
      m1.solveInPlace(e, railLo_, railHi_);
      railInverse_.col(2 * i + c) = e.segment(railLo_, B);
    }
}

// J7: g_r's entries, the scalars, and z = M1^-1 (g_r n + c p). M1 is block diagonal (beams
// share mass only through pins, xi sits alone on the diagonal), so g_r n needs solving only
// on the rail's block: by a solve there, or as sum_i n_c N*_i M1^-1 e_i from the kept columns,
// one matrix-vector product over the support's nodes (the same up to round-off).
void TranslationalJoint::fillSolve(JointKinematics& jk, const BandedLdlt& m1,
                                   Eigen::Ref<Eigen::VectorXd> z) const {
  const Beam& N = model_->beams[spec().rail];
  for (int c = 0; c < 2; ++c) {
    jk.gIndex[c].clear();
    jk.gValue[c].clear();
    for (std::size_t e = 0; e < jk.rail.size(); ++e) {
      const int i = N.offset + 3 * jk.rail.index[e] + c, f = model_->freeIndex[i];
      if (f < 0) continue;
      jk.gIndex[c].push_back(f);
      jk.gValue[c].push_back(model_->freeScale[i] * jk.rail.N[e]);
    }
  }
  const Eigen::Vector2d& t = jk.tangent;
  jk.a = mkk_ * t;
  jk.tau = t.dot(jk.a);
  jk.n = Eigen::Vector2d(-t.y(), t.x());
  jk.p = mInv_ * jk.n;
  jk.beta = detM_ / jk.tau;
  const int B = railHi_ - railLo_;
  if (railInverse_.size() > 0) {
    z.noalias() = cInverse_ * jk.p;
    if (jk.rail.size() == 0) return;
    const auto [lo, hi] = std::minmax_element(jk.rail.index.begin(), jk.rail.index.end());
    jk.weightsFirst = *lo;
    jk.weightsCount = *hi - *lo + 1;
    auto w = jk.weights.head(2 * jk.weightsCount);
    w.setZero();
    for (std::size_t e = 0; e < jk.rail.size(); ++e)
      for (int c = 0; c < 2; ++c)
        w[2 * (jk.rail.index[e] - jk.weightsFirst) + c] = jk.rail.N[e] * jk.n[c];
    z.segment(railLo_, B).noalias() +=
        railInverse_.middleCols(2 * jk.weightsFirst, 2 * jk.weightsCount) * w;
  } else {
    z.setZero();
    for (int c = 0; c < 2; ++c)
      for (std::size_t e = 0; e < jk.gIndex[c].size(); ++e)
        z[jk.gIndex[c][e]] += jk.n[c] * jk.gValue[c][e];
    if (B > 0) m1.solveInPlace(z, railLo_, railHi_);
    z.noalias() += cInverse_ * jk.p;
  }
}

double TranslationalJoint::hDot(const JointKinematics& jk, const Eigen::Vector2d& gamma,
                                const Eigen::Vector2d& kappa,
                                const Eigen::Ref<const Eigen::VectorXd>& x) const {
  double sum = 0.0;
  for (int c = 0; c < 2; ++c) {
    double g = 0.0;
    for (std::size_t e = 0; e < jk.gIndex[c].size(); ++e) g += jk.gValue[c][e] * x[jk.gIndex[c][e]];
    sum += gamma[c] * g;
  }
  for (const CEntry& e : c_) sum += (e.cx * kappa.x() + e.cy * kappa.y()) * x[e.row];
  return sum;
}

void TranslationalJoint::hSubtract(const JointKinematics& jk, double s,
                                   const Eigen::Vector2d& gamma, const Eigen::Vector2d& kappa,
                                   Eigen::Ref<Eigen::VectorXd> x) const {
  for (int c = 0; c < 2; ++c) {
    const double sc = s * gamma[c];
    for (std::size_t e = 0; e < jk.gIndex[c].size(); ++e)
      x[jk.gIndex[c][e]] -= sc * jk.gValue[c][e];
  }
  for (const CEntry& e : c_) x[e.row] -= s * (e.cx * kappa.x() + e.cy * kappa.y());
}

double TranslationalJoint::wDot(const JointKinematics& jk,
                                const Eigen::Ref<const Eigen::VectorXd>& x) const {
  return hDot(jk, jk.n, jk.p, x);
}

double TranslationalJoint::eliminateXi(const JointKinematics& jk,
                                       Eigen::Ref<Eigen::VectorXd> x) const {
  const double bXi = x[xi()];
  x[xi()] = 0.0;
  hSubtract(jk, bXi / jk.tau, jk.a, jk.tangent, x);
  return bXi;
}

void TranslationalJoint::recoverXi(const JointKinematics& jk, double bXi,
                                   Eigen::Ref<Eigen::VectorXd> x) const {
  x[xi()] = (bXi - hDot(jk, jk.a, jk.tangent, x)) / jk.tau;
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
