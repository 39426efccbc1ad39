#include "engine/dynamics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "engine/loads.hpp"
#include "engine/mass_matrix.hpp"
#include "engine/shape_table.hpp"
#include "engine/strain_energy.hpp"

namespace efgsim {
namespace {

// Restriction of a full-numbered sparse matrix to the generalized coordinates.
Eigen::SparseMatrix<double> restrictToFree(const Eigen::SparseMatrix<double>& A, const Model& m) {
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < A.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it) {
      const int i = m.freeIndex[it.row()], j = m.freeIndex[it.col()];
      if (i >= 0 && j >= 0) t.emplace_back(i, j, it.value());
    }
  Eigen::SparseMatrix<double> R(m.freeSize, m.freeSize);
  R.setFromTriplets(t.begin(), t.end());
  return R;
}

// Penalty constraints: energy alpha/2 g^2 and force alpha g dg/dd, with g = sum c_k d_k.
double addPenalty(const Model& m, const Eigen::VectorXd& d, Eigen::VectorXd* f) {
  double energy = 0.0;
  for (const ConstraintRow& c : m.constraints) {
    if (c.method != BoundaryMethod::Penalty) continue;
    double g = 0.0;
    for (auto [i, v] : c.coeffs) g += v * d[i];
    energy += 0.5 * c.penalty * g * g;
    if (f)
      for (auto [i, v] : c.coeffs) (*f)[i] += c.penalty * g * v;
  }
  return energy;
}

// Shape functions of a rail at s; beyond the rail's ends they are continued linearly (C1),
// which only matters while an end stop is compressed.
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

constexpr int kCols = 5;  // Woodbury columns per joint: c_x, c_y, g_x, g_y, e_xi

}  // namespace

Dynamics Dynamics::build(const Model& model) {
  Dynamics dyn;
  dyn.model_ = &model;
  dyn.exact_ = model.solver.jointMass == SolverSpec::JointMass::Exact;
  for (const Beam& b : model.beams) {
    if (!(b.rhoA > 0.0))
      throw ModelError("beam." + b.name + ".rhoA", "a dynamic scene needs rhoA > 0 on every beam");
    if (!(b.rhoI > 0.0))
      throw ModelError("beam." + b.name + ".rhoI", "a dynamic scene needs rhoI > 0 on every beam");
  }
  if (!model.joints.empty() && model.lagrangeCount() > 0)
    throw ModelError(model.constraints.front().key,
                     "Lagrange multiplier supports cannot be combined with joints; use "
                     "boundary = \"modified\" or \"penalty\"");
  dyn.fullMass_ = massMatrix(model);
  dyn.mass0_ = restrictToFree(dyn.fullMass_, model);
  // Joints: the columns of M_full at the slider point, and mu on the xi diagonal.
  for (const Joint& j : model.joints) {
    JointData jd;
    for (auto [col, out] : {std::pair{j.uFull, &jd.colU}, std::pair{j.vFull, &jd.colV}})
      for (Eigen::SparseMatrix<double>::InnerIterator it(dyn.fullMass_, col); it; ++it)
        if (it.value() != 0.0) out->emplace_back(static_cast<int>(it.row()), it.value());
    jd.mkk << dyn.fullMass_.coeff(j.uFull, j.uFull), dyn.fullMass_.coeff(j.uFull, j.vFull),
        dyn.fullMass_.coeff(j.vFull, j.uFull), dyn.fullMass_.coeff(j.vFull, j.vFull);
    jd.mu = jd.mkk(0, 0);
    dyn.mass0_.coeffRef(j.xi, j.xi) += jd.mu;
    const Beam& M = model.beams[j.slider];
    const Beam& N = model.beams[j.rail];
    jd.X0 = M.reference(j.sliderX);
    jd.railStart = N.start;
    jd.railAxis = Eigen::Vector2d(std::cos(N.phi0), std::sin(N.phi0));
    jd.railLo = model.freeSize;
    jd.railHi = 0;
    for (int i = N.offset; i < N.offset + N.params(); ++i)
      if (model.freeIndex[i] >= 0) {
        jd.railLo = std::min(jd.railLo, model.freeIndex[i]);
        jd.railHi = std::max(jd.railHi, model.freeIndex[i] + 1);
      }
    dyn.joints_.push_back(std::move(jd));
  }
  if (!dyn.massFactor_.factor(dyn.mass0_))
    throw ModelError("beam", "the mass matrix is not positive definite");
  // Constant Woodbury columns c_x, c_y (M_full's slider columns on the other coordinates) and
  // e_xi, and their images under M0^-1.
  const int n = model.freeSize, J = static_cast<int>(model.joints.size());
  dyn.constU_ = Eigen::MatrixXd::Zero(n, kCols * J);
  for (int k = 0; k < J; ++k) {
    const JointData& jd = dyn.joints_[k];
    for (auto [col, c] : {std::pair{&jd.colU, 0}, std::pair{&jd.colV, 1}})
      for (auto [i, v] : *col)
        if (model.freeIndex[i] >= 0) dyn.constU_(model.freeIndex[i], kCols * k + c) += v;
    dyn.constU_(model.joints[k].xi, kCols * k + 4) = 1.0;
  }
  dyn.constZ_ = dyn.constU_;
  for (int c = 0; c < dyn.constZ_.cols(); ++c) dyn.massFactor_.solveInPlace(dyn.constZ_.col(c));
  // External loads as full vectors with a unit factor.
  for (const LoadSpec& l : model.loads) {
    dyn.loadVectors_.push_back(loadVector(model, l));
    dyn.histories_.push_back(&l.history);
    for (double t : l.history.breakpoints()) dyn.breakpoints_.push_back(t);
  }
  std::sort(dyn.breakpoints_.begin(), dyn.breakpoints_.end());
  dyn.breakpoints_.erase(std::unique(dyn.breakpoints_.begin(), dyn.breakpoints_.end()),
                         dyn.breakpoints_.end());
  // Lagrange multipliers: constant linear constraints G qdd = 0 (and G q = G qdot = 0 at t=0).
  const int k = model.lagrangeCount();
  if (k > 0) {
    dyn.g_ = Eigen::MatrixXd::Zero(k, n);
    int row = 0;
    for (const ConstraintRow& c : model.constraints) {
      if (c.method != BoundaryMethod::Lagrange) continue;
      for (auto [i, v] : c.coeffs)
        if (model.freeIndex[i] >= 0) dyn.g_(row, model.freeIndex[i]) += v;
      ++row;
    }
    dyn.y_ = dyn.g_.transpose();
    for (int r = 0; r < k; ++r) dyn.massFactor_.solveInPlace(dyn.y_.col(r));
    const Eigen::MatrixXd S = dyn.g_ * dyn.y_;
    dyn.sInv_ = S.inverse();
  }
  // The paper's constant mass matrix: the Woodbury data frozen at q0 = 0.
  if (J > 0) {
    dyn.frozen_ = dyn.workspace();
    Eigen::VectorXd full(model.fullSize);
    dyn.expand(Eigen::VectorXd::Zero(n), full, dyn.frozen_);
    dyn.fillWoodbury(dyn.frozen_);
  }
  return dyn;
}

State Dynamics::initialState() const {
  State s;
  s.q = Eigen::VectorXd::Zero(size());
  s.qdot = Eigen::VectorXd::Zero(size());
  return s;
}

DynamicsWorkspace Dynamics::workspace() const {
  DynamicsWorkspace ws;
  const int full = model_->fullSize, n = size();
  ws.full = ws.fullVel = ws.fullForce = ws.y = Eigen::VectorXd::Zero(full);
  ws.rhs = Eigen::VectorXd::Zero(n);
  ws.lambda = ws.lambda2 = Eigen::VectorXd::Zero(model_->lagrangeCount());
  for (const Joint& j : model_->joints) {
    JointKinematics k;
    k.rail.reserve(model_->beams[j.rail].shape->maxSupport());
    ws.joints.push_back(std::move(k));
  }
  const int m = kCols * static_cast<int>(model_->joints.size());
  ws.U = constU_;
  ws.Z = constZ_;
  ws.capacitance = Eigen::MatrixXd::Zero(m, m);
  ws.lu = Eigen::PartialPivLU<Eigen::MatrixXd>(m);
  ws.small = ws.small2 = Eigen::VectorXd::Zero(m);
  return ws;
}

void Dynamics::expand(const Eigen::VectorXd& q, Eigen::VectorXd& full, DynamicsWorkspace& ws) const {
  const Model& m = *model_;
  for (int i = 0; i < m.fullSize; ++i) {
    const int f = m.freeIndex[i];
    full[i] = f >= 0 ? q[f] : 0.0;
  }
  // Eq. 26 / 31-32: the slider point lies on the deformed rail at s = x_B^N + xi.
  for (std::size_t k = 0; k < m.joints.size(); ++k) {
    const Joint& j = m.joints[k];
    const JointData& jd = joints_[k];
    const Beam& N = m.beams[j.rail];
    JointKinematics& jk = ws.joints[k];
    jk.s = j.railX0 + q[j.xi];
    railShape(N, jk.s, jk.rail);
    Eigen::Vector2d r = jd.railStart + jk.s * jd.railAxis;
    jk.tangent = jd.railAxis;
    jk.curvature.setZero();
    for (std::size_t e = 0; e < jk.rail.size(); ++e) {
      const Eigen::Vector2d di = full.segment<2>(N.offset + 3 * jk.rail.index[e]);
      r += jk.rail.N[e] * di;
      jk.tangent += jk.rail.dN[e] * di;
      jk.curvature += jk.rail.d2N[e] * di;
    }
    full[j.uFull] = r.x() - jd.X0.x();
    full[j.vFull] = r.y() - jd.X0.y();
  }
}

void Dynamics::expandVelocity(const Eigen::VectorXd& qdot, Eigen::VectorXd& fullVel,
                              const DynamicsWorkspace& ws) const {
  const Model& m = *model_;
  for (int i = 0; i < m.fullSize; ++i) {
    const int f = m.freeIndex[i];
    fullVel[i] = f >= 0 ? qdot[f] : 0.0;
  }
  for (std::size_t k = 0; k < m.joints.size(); ++k) {
    const Joint& j = m.joints[k];
    const JointKinematics& jk = ws.joints[k];
    const Beam& N = m.beams[j.rail];
    Eigen::Vector2d v = jk.tangent * qdot[j.xi];
    for (std::size_t e = 0; e < jk.rail.size(); ++e)
      v += jk.rail.N[e] * fullVel.segment<2>(N.offset + 3 * jk.rail.index[e]);
    fullVel[j.uFull] = v.x();
    fullVel[j.vFull] = v.y();
  }
}

void Dynamics::expand(const Eigen::VectorXd& q, Eigen::VectorXd& full) const {
  DynamicsWorkspace ws = workspace();
  expand(q, full, ws);
}

Eigen::VectorXd Dynamics::fullVelocity(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const {
  DynamicsWorkspace ws = workspace();
  expand(q, ws.full, ws);
  Eigen::VectorXd v(model_->fullSize);
  expandVelocity(qdot, v, ws);
  return v;
}

void Dynamics::applyJT(const Eigen::VectorXd& F, Eigen::VectorXd& Q,
                       const DynamicsWorkspace& ws) const {
  const Model& m = *model_;
  for (int i = 0; i < m.fullSize; ++i) {
    const int f = m.freeIndex[i];
    if (f >= 0) Q[f] += F[i];
  }
  for (std::size_t k = 0; k < m.joints.size(); ++k) {
    const Joint& j = m.joints[k];
    const JointKinematics& jk = ws.joints[k];
    const Beam& N = m.beams[j.rail];
    const Eigen::Vector2d Fk(F[j.uFull], F[j.vFull]);
    Q[j.xi] += jk.tangent.dot(Fk);  // the force along the rail drives xi
    for (std::size_t e = 0; e < jk.rail.size(); ++e) {
      const int i = N.offset + 3 * jk.rail.index[e];
      const int fu = m.freeIndex[i], fv = m.freeIndex[i + 1];
      if (fu >= 0) Q[fu] += jk.rail.N[e] * Fk.x();
      if (fv >= 0) Q[fv] += jk.rail.N[e] * Fk.y();
    }
  }
}

// M(q) = M0 + sum_j W_j S_j W_j^T with W_j = [c_x c_y g_x g_y e_xi] and
// S_j = [[0 0 1 0 0] [0 0 0 1 0] [1 0 m_xx m_xy 0] [0 1 m_yx m_yy 0] [0 0 0 0 -mu]]:
// c = P' M_full E_k (constant), g = G' (the slider rows of J: tangent on xi, N_i on the rail),
// m = E_k' M_full E_k. See docs/joint-dynamics.md.
void Dynamics::fillWoodbury(DynamicsWorkspace& ws) const {
  const Model& m = *model_;
  const int J = static_cast<int>(m.joints.size());
  for (int k = 0; k < J; ++k) {
    const Joint& j = m.joints[k];
    const JointKinematics& jk = ws.joints[k];
    const Beam& N = m.beams[j.rail];
    for (int c = 0; c < 2; ++c) {
      auto col = ws.U.col(kCols * k + 2 + c);
      col.setZero();
      col[j.xi] = jk.tangent[c];
      for (std::size_t e = 0; e < jk.rail.size(); ++e) {
        const int f = m.freeIndex[N.offset + 3 * jk.rail.index[e] + c];
        if (f >= 0) col[f] += jk.rail.N[e];
      }
      // M0 is block diagonal (beams do not share mass, xi sits alone on the diagonal), so
      // only the rail's block and xi need solving.
      auto z = ws.Z.col(kCols * k + 2 + c);
      z = col;
      const JointData& jd = joints_[k];
      if (jd.railHi > jd.railLo) massFactor_.solveInPlace(z, jd.railLo, jd.railHi);
      z[j.xi] /= jd.mu;
    }
  }
  ws.capacitance.noalias() = ws.U.transpose() * ws.Z;
  for (int k = 0; k < J; ++k) {
    // S_j^-1 = [[-m, I, 0], [I, 0, 0], [0, 0, -1/mu]] for the ordering (c, g, e_xi).
    const Eigen::Matrix2d& mkk = joints_[k].mkk;
    const int o = kCols * k;
    ws.capacitance.block<2, 2>(o, o) -= mkk;
    ws.capacitance.block<2, 2>(o, o + 2) += Eigen::Matrix2d::Identity();
    ws.capacitance.block<2, 2>(o + 2, o) += Eigen::Matrix2d::Identity();
    ws.capacitance(o + 4, o + 4) -= 1.0 / joints_[k].mu;
  }
  ws.lu.compute(ws.capacitance);
}

void Dynamics::solveMass(Eigen::VectorXd& x, DynamicsWorkspace& ws, bool frozen) const {
  massFactor_.solveInPlace(x);
  if (model_->joints.empty()) return;
  // Woodbury: M^-1 b = y - Z C^-1 U' y, y = M0^-1 b, Z = M0^-1 U, C = S^-1 + U' Z.
  const DynamicsWorkspace& w = frozen ? frozen_ : ws;
  ws.small.noalias() = w.U.transpose() * x;
  ws.small2 = w.lu.solve(ws.small);
  x.noalias() -= w.Z * ws.small2;
}

void Dynamics::externalForce(double t, int side, Eigen::VectorXd& f) const {
  f.setZero();
  for (std::size_t l = 0; l < loadVectors_.size(); ++l) {
    const double s = histories_[l]->factor(t, side);
    if (s != 0.0) f += s * loadVectors_[l];
  }
}

bool Dynamics::loadsActive(double t) const {
  for (std::size_t l = 0; l < loadVectors_.size(); ++l)
    if (histories_[l]->factor(t) != 0.0 && loadVectors_[l].squaredNorm() > 0.0) return true;
  return false;
}

double Dynamics::stopClearance(int k, const Eigen::VectorXd& q) const {
  const Joint& j = model_->joints[k];
  const double L = model_->beams[j.rail].length;
  const double s = j.railX0 + q[j.xi];
  return std::min(s - j.stopGap, (L - j.stopGap) - s);
}

int Dynamics::stopSide(int k, const Eigen::VectorXd& q) const {
  const Joint& j = model_->joints[k];
  if (!j.stop) return 0;
  const double L = model_->beams[j.rail].length;
  const double s = j.railX0 + q[j.xi];
  if (s < j.stopGap) return -1;
  if (s > L - j.stopGap) return +1;
  return 0;
}

// The end stop (paper Sec. 6.3): within the gap of a rail end, a spring k along the rail.
double Dynamics::stopForce(int k, const Eigen::VectorXd& q) const {
  const Joint& j = model_->joints[k];
  if (!j.stop) return 0.0;
  const double L = model_->beams[j.rail].length;
  const double s = j.railX0 + q[j.xi];
  if (s < j.stopGap) return j.stopStiffness * (j.stopGap - s);
  if (s > L - j.stopGap) return -j.stopStiffness * (s - (L - j.stopGap));
  return 0.0;
}

double Dynamics::stopEnergy(const Eigen::VectorXd& q) const {
  double e = 0.0;
  for (std::size_t k = 0; k < model_->joints.size(); ++k) {
    const double f = stopForce(static_cast<int>(k), q);
    if (f != 0.0) e += 0.5 * f * f / model_->joints[k].stopStiffness;
  }
  return e;
}

std::pair<double, double> Dynamics::stopBounds(int k) const {
  const Joint& j = model_->joints[k];
  const double L = model_->beams[j.rail].length;
  return {j.stopGap - j.railX0, L - j.stopGap - j.railX0};
}

void Dynamics::stopDirection(int k, const Eigen::VectorXd& q, Eigen::VectorXd& z,
                             DynamicsWorkspace& ws) const {
  expand(q, ws.full, ws);
  if (exact_) fillWoodbury(ws);
  z.setZero();
  z[model_->joints[k].xi] = 1.0;
  solveMass(z, ws, !exact_);
}

double Dynamics::acceleration(double t, int side, const Eigen::VectorXd& q,
                              const Eigen::VectorXd& qdot, Eigen::VectorXd& qdd,
                              DynamicsWorkspace& ws, bool withStops) const {
  const Model& m = *model_;
  expand(q, ws.full, ws);
  expandVelocity(qdot, ws.fullVel, ws);
  // Eq. 44: M Zdot = f - K(D); here f_int = dPi_s/dd (Eq. 39) plus penalty forces.
  ws.fullForce.setZero();
  strainEnergy(m, ws.full, false, &ws.fullForce, nullptr);
  addPenalty(m, ws.full, &ws.fullForce);
  externalForce(t, side, ws.y);
  const double power = ws.y.dot(ws.fullVel);
  ws.y -= ws.fullForce;
  // Exact M(q): the velocity-quadratic force -M_full Jdot qdot, where Jdot qdot lives on the
  // slider rows: xidot^2 r_N'' + 2 xidot sum N_i' ddot_i (docs/joint-dynamics.md, Eq. J7).
  if (exact_)
    for (std::size_t k = 0; k < m.joints.size(); ++k) {
      const Joint& j = m.joints[k];
      const JointKinematics& jk = ws.joints[k];
      const Beam& N = m.beams[j.rail];
      const double xd = qdot[j.xi];
      Eigen::Vector2d a = xd * xd * jk.curvature;
      for (std::size_t e = 0; e < jk.rail.size(); ++e)
        a += 2.0 * xd * jk.rail.dN[e] * ws.fullVel.segment<2>(N.offset + 3 * jk.rail.index[e]);
      for (auto [i, v] : joints_[k].colU) ws.y[i] -= v * a.x();
      for (auto [i, v] : joints_[k].colV) ws.y[i] -= v * a.y();
    }
  ws.rhs.setZero();
  applyJT(ws.y, ws.rhs, ws);
  if (withStops)
    for (std::size_t k = 0; k < m.joints.size(); ++k) {
      const double f = stopForce(static_cast<int>(k), q);
      ws.rhs[m.joints[k].xi] += f;
      ws.stopHits += f != 0.0;
    }
  qdd = ws.rhs;
  if (exact_ && !m.joints.empty()) fillWoodbury(ws);
  solveMass(qdd, ws, !exact_);
  if (g_.rows() > 0) {  // project onto G qdd = 0
    ws.lambda.noalias() = g_ * qdd;
    ws.lambda2.noalias() = sInv_ * ws.lambda;
    qdd.noalias() -= y_ * ws.lambda2;
  }
  return power;
}

double Dynamics::kineticEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const {
  const Eigen::VectorXd v = fullVelocity(q, qdot);
  return 0.5 * v.dot(fullMass_ * v);
}

double Dynamics::potentialEnergy(const Eigen::VectorXd& q) const {
  Eigen::VectorXd full(model_->fullSize);
  expand(q, full);
  return strainEnergy(*model_, full, false, nullptr, nullptr) + addPenalty(*model_, full, nullptr);
}

double Dynamics::mechanicalEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                                  DynamicsWorkspace& ws) const {
  expand(q, ws.full, ws);
  expandVelocity(qdot, ws.fullVel, ws);
  ws.fullForce.noalias() = fullMass_ * ws.fullVel;
  const double kinetic = 0.5 * ws.fullVel.dot(ws.fullForce);
  return kinetic + strainEnergy(*model_, ws.full, false, nullptr, nullptr) +
         addPenalty(*model_, ws.full, nullptr) + stopEnergy(q);
}

double Dynamics::jointResidual(int k, const Eigen::VectorXd& q) const {
  const Joint& j = model_->joints[k];
  Eigen::VectorXd full(model_->fullSize);
  expand(q, full);
  const Beam& M = model_->beams[j.slider];
  const Beam& N = model_->beams[j.rail];
  // From beam M: its own interpolation at x_B^M. From beam N: its field at s.
  const Eigen::Vector2d rM = M.reference(j.sliderX) + fieldAt(M, full, j.sliderX).head<2>();
  const double s = j.railX0 + q[j.xi];
  ShapeEval e;
  e.reserve(N.shape->maxSupport());
  railShape(N, s, e);
  Eigen::Vector2d rN = N.reference(s);
  for (std::size_t i = 0; i < e.size(); ++i) rN += e.N[i] * full.segment<2>(N.offset + 3 * e.index[i]);
  return (rM - rN).norm();
}

double Dynamics::stopFrequency(const Eigen::VectorXd& q) const {
  DynamicsWorkspace ws = workspace();
  return stopFrequency(q, ws);
}

// omega^2 = k / m_eff with 1 / m_eff = (M(q)^-1)_xixi, the compliance of xi.
double Dynamics::stopFrequency(const Eigen::VectorXd& q, DynamicsWorkspace& ws) const {
  double omega = 0.0;
  expand(q, ws.full, ws);
  if (exact_ && !model_->joints.empty()) fillWoodbury(ws);
  for (const Joint& j : model_->joints) {
    if (!j.stop) continue;
    ws.rhs.setZero();
    ws.rhs[j.xi] = 1.0;
    solveMass(ws.rhs, ws, !exact_);
    omega = std::max(omega, std::sqrt(j.stopStiffness * ws.rhs[j.xi]));
  }
  return omega;
}

double Dynamics::maxEigenvalue(const Eigen::VectorXd& q, int iterations, bool engagedStops) const {
  DynamicsWorkspace ws = workspace();
  expand(q, ws.full, ws);
  if (exact_ && !model_->joints.empty()) fillWoodbury(ws);
  std::vector<Eigen::Triplet<double>> trip;
  strainEnergy(*model_, ws.full, false, nullptr, &trip);
  for (const ConstraintRow& c : model_->constraints)
    if (c.method == BoundaryMethod::Penalty)
      for (auto [i, v] : c.coeffs)
        for (auto [j, w] : c.coeffs) trip.emplace_back(i, j, c.penalty * v * w);
  Eigen::SparseMatrix<double> K(model_->fullSize, model_->fullSize);
  K.setFromTriplets(trip.begin(), trip.end());
  // Power iteration on M^-1 J' K J (plus the stop springs that are engaged, if asked).
  Eigen::VectorXd x(size()), y(size()), jx(model_->fullSize), kjx(model_->fullSize);
  for (int i = 0; i < size(); ++i) x[i] = 1.0 + 0.37 * std::sin(1.7 * i + 0.3);
  auto applyK = [&](const Eigen::VectorXd& in, Eigen::VectorXd& out) {
    expandVelocity(in, jx, ws);
    kjx = K * jx;
    out.setZero();
    applyJT(kjx, out, ws);
    for (std::size_t k = 0; k < model_->joints.size() && engagedStops; ++k)
      if (stopSide(static_cast<int>(k), q) != 0)
        out[model_->joints[k].xi] += model_->joints[k].stopStiffness * in[model_->joints[k].xi];
  };
  double lambda = 0.0;
  Eigen::VectorXd kx(size()), mx(size());
  for (int it = 0; it < iterations; ++it) {
    applyK(x, y);
    solveMass(y, ws, !exact_);
    if (g_.rows() > 0) y -= y_ * (sInv_ * (g_ * y));
    const double nrm = y.norm();
    if (!(nrm > 0.0)) return 0.0;
    x = y / nrm;
    applyK(x, kx);
    expandVelocity(x, jx, ws);
    lambda = x.dot(kx) / jx.dot(fullMass_ * jx);
  }
  return lambda;
}

Eigen::MatrixXd Dynamics::generalizedMass(const Eigen::VectorXd& q) const {
  DynamicsWorkspace ws = workspace();
  expand(q, ws.full, ws);
  if (!model_->joints.empty()) fillWoodbury(ws);
  const DynamicsWorkspace& w = exact_ ? ws : frozen_;
  Eigen::MatrixXd M = Eigen::MatrixXd(mass0_);
  for (std::size_t k = 0; k < model_->joints.size(); ++k) {
    Eigen::Matrix<double, kCols, kCols> S = Eigen::Matrix<double, kCols, kCols>::Zero();
    S.block<2, 2>(0, 2).setIdentity();
    S.block<2, 2>(2, 0).setIdentity();
    S.block<2, 2>(2, 2) = joints_[k].mkk;
    S(4, 4) = -joints_[k].mu;
    const auto W = w.U.middleCols(kCols * static_cast<int>(k), kCols);
    M += W * S * W.transpose();
  }
  return M;
}

}  // namespace efgsim
