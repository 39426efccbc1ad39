#include "engine/dynamics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "engine/drive.hpp"
#include "engine/initial_motion.hpp"
#include "engine/loads.hpp"
#include "engine/mass_matrix.hpp"
#include "engine/shape_table.hpp"
#include "engine/static_start.hpp"
#include "engine/strain_energy.hpp"
#include "engine/translational_joint.hpp"

namespace efgsim {
namespace {

// Restriction of a full-numbered sparse matrix to the generalized coordinates.
Eigen::SparseMatrix<double> restrictToFree(const Eigen::SparseMatrix<double>& A, const Model& m) {
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < A.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it) {
      const int i = m.freeIndex[it.row()], j = m.freeIndex[it.col()];
      if (i >= 0 && j >= 0)
        t.emplace_back(i, j, m.freeScale[it.row()] * m.freeScale[it.col()] * it.value());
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

constexpr int kCols = TranslationalJoint::kRank;  // columns of U per joint (J6)

}  // namespace

Dynamics Dynamics::build(Model model) {
  return build(std::make_shared<const Model>(std::move(model)));
}

// The stages of the build: M_full, M0, M1 and the joints' constant parts; their data for the
// solve; the loads; the Lagrange rows; the paper's frozen M for joint_mass = "constant".
Dynamics Dynamics::build(std::shared_ptr<const Model> shared) {
  const Model& model = *shared;
  Dynamics dyn;
  dyn.model_ = std::move(shared);
  dyn.exact_ = model.solver.jointMass == SolverSpec::JointMass::Exact;
  dyn.identity_ = model.joints.empty() && model.fullSize == model.freeSize;  // d = q, if:
  for (int i = 0; i < model.fullSize && dyn.identity_; ++i)
    dyn.identity_ = model.freeIndex[i] == i && model.freeScale[i] == 1.0;
  for (int i = 0; i < model.fullSize; ++i) {
    const int f = model.freeIndex[i];
    if (f < 0) continue;
    Run* last = dyn.runs_.empty() ? nullptr : &dyn.runs_.back();
    if (last && last->full + last->length == i && last->free + last->length == f &&
        last->scale == model.freeScale[i])
      ++last->length;
    else
      dyn.runs_.push_back({i, f, 1, model.freeScale[i]});
  }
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
  dyn.buildMass();  // and buildJointSolve, which needs M1
  dyn.buildLoads();
  dyn.buildLagrange();
  // [initial]: the static start (refused with a rigid motion; the drives' coordinates held at
  // g(0) = 0), then qdot checked against the constraints, then the drives' rates at t = 0.
  std::vector<int> held;
  for (const Drive& d : model.drives) held.push_back(d.coordinate);
  dyn.initialQ_ =
      model.initial.isStatic ? staticStart(model, held) : Eigen::VectorXd::Zero(model.freeSize);
  dyn.initialQdot_ = initialVelocity(model);
  startDrives(model, dyn.initialQdot_);  // engine/drive.cpp
  // The paper's constant mass matrix: the mass data frozen at q0 = 0.
  if (!model.joints.empty()) {
    dyn.frozen_ = dyn.workspace();
    Eigen::VectorXd full(model.fullSize);
    dyn.expand(Eigen::VectorXd::Zero(model.freeSize), full, dyn.frozen_);
    dyn.fillSolve(dyn.frozen_);
    dyn.fillMassColumns(dyn.frozen_);
  }
  return dyn;
}

// M_full (Eq. 38), M0 = P' M_full P with mu on each xi diagonal (J6), and M1 = M0 - the
// joints' c m^-1 c' (J7), factored once.
void Dynamics::buildMass() {
  const Model& model = *model_;
  fullMass_ = massMatrix(model);
  mass0_ = restrictToFree(fullMass_, model);
  for (int k = 0; k < static_cast<int>(model.joints.size()); ++k) {
    joints_.emplace_back(model, k, fullMass_);
    mass0_.coeffRef(joints_.back().xi(), joints_.back().xi()) += joints_.back().mu();
    const Joint& j = model.joints[k];
    if (j.stop)
      stops_.emplace_back(EndStop(j, k, model.beams[j.rail].length));
    else
      stops_.emplace_back(std::nullopt);
  }
  buildDrives();
  Eigen::SparseMatrix<double> mass1 = mass0_;
  if (!joints_.empty()) {
    std::vector<Eigen::Triplet<double>> t;
    for (const TranslationalJoint& j : joints_) j.addCondensation(t);
    Eigen::SparseMatrix<double> condensation(mass0_.rows(), mass0_.cols());
    condensation.setFromTriplets(t.begin(), t.end());
    mass1 += condensation;
  }
  if (!massFactor_.factor(mass1))
    throw ModelError("beam", "the mass matrix is not positive definite");
  buildJointSolve(mass1);
}

// Drives (engine/drive.hpp): M's column of each driven coordinate k is kept for the inertia
// term -M_fk qdd_k and the reaction; in M0 the row and column of k become the identity, so that
// the factor solves M_ff qdd_f = rhs_f and leaves qdd_k = rhs_k.
void Dynamics::buildDrives() {
  const Model& model = *model_;
  if (model.drives.empty()) return;
  std::vector<char> isDriven(model.freeSize, 0);
  for (const Drive& d : model.drives) {
    DriveTerm term;
    term.k = d.coordinate;
    term.w = d.weight;
    term.profile = &d.profile;
    for (Eigen::SparseMatrix<double>::InnerIterator it(mass0_, d.coordinate); it; ++it) {
      if (it.row() == d.coordinate)
        term.diagonal = it.value();
      else
        term.column.emplace_back(static_cast<int>(it.row()), it.value());
    }
    drives_.push_back(std::move(term));
    isDriven[d.coordinate] = 1;
    for (double t : d.profile.breakpoints()) breakpoints_.push_back(t);
  }
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < mass0_.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(mass0_, k); it; ++it)
      if (!isDriven[it.row()] && !isDriven[it.col()])
        t.emplace_back(it.row(), it.col(), it.value());
  for (const DriveTerm& d : drives_) t.emplace_back(d.k, d.k, 1.0);
  mass0_.setFromTriplets(t.begin(), t.end());
}

bool Dynamics::driven(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                      DynamicsWorkspace& ws) const {
  if (drives_.empty()) return false;
  ws.qDriven = q;
  ws.vDriven = qdot;
  for (const DriveTerm& d : drives_) {
    ws.qDriven[d.k] = d.profile->value(t) / d.w;
    ws.vDriven[d.k] = d.profile->rate(t) / d.w;
  }
  return true;
}

double Dynamics::driveEnergyScale() const {
  double e = 0.0;
  for (const DriveTerm& d : drives_) {
    const double v = d.profile->maxRate() / d.w;
    e += 0.5 * d.diagonal * v * v;
  }
  return e;
}

void Dynamics::imposeDrives(State& s) const {
  for (const DriveTerm& d : drives_) {
    s.q[d.k] = d.profile->value(s.t) / d.w;
    s.qdot[d.k] = d.profile->rate(s.t) / d.w;
  }
}

// rhs_f -= M_fk qdd_k, rhs_k = qdd_k = g''(t) / w; Q_k, the generalized force the other terms
// put on k, is kept in ws.driveReaction for driveReactions().
void Dynamics::driveRhs(double t, DynamicsWorkspace& ws) const {
  for (std::size_t i = 0; i < drives_.size(); ++i) {
    const DriveTerm& d = drives_[i];
    const double a = d.profile->acceleration(t) / d.w;
    ws.driveReaction[i] = ws.rhs[d.k];
    for (auto [row, v] : d.column) ws.rhs[row] -= v * a;
    ws.rhs[d.k] = a;
  }
}

// R = (M qdd - Q)_k / w, the force (or moment) the drive applies to its component, and the
// drives' power sum R g'(t).
double Dynamics::driveReactions(double t, const Eigen::VectorXd& qdd, DynamicsWorkspace& ws) const {
  double power = 0.0;
  for (std::size_t i = 0; i < drives_.size(); ++i) {
    const DriveTerm& d = drives_[i];
    double mq = d.diagonal * qdd[d.k];
    for (auto [row, v] : d.column) mq += v * qdd[row];
    ws.driveReaction[i] = (mq - ws.driveReaction[i]) / d.w;
    power += ws.driveReaction[i] * d.profile->rate(t);
  }
  return power;
}

// J6: the constant columns c_x, c_y (M_full's slider columns on the other coordinates) and
// e_xi of the dense form; J7: each joint's constant data for the solve with M1.
void Dynamics::buildJointSolve(const Eigen::SparseMatrix<double>& mass1) {
  const int n = model_->freeSize, J = static_cast<int>(joints_.size());
  constU_ = Eigen::MatrixXd::Zero(n, kCols * J);
  for (int k = 0; k < J; ++k) joints_[k].constantColumns(constU_.middleCols(kCols * k, kCols));
  for (TranslationalJoint& j : joints_) j.prepareSolve(mass1, massFactor_);
}

// External loads as full vectors with a unit factor, and their histories' breakpoints.
void Dynamics::buildLoads() {
  for (const LoadSpec& l : model_->loads) {
    loadVectors_.push_back(loadVector(*model_, l));
    histories_.push_back(&l.history);
    for (double t : l.history.breakpoints()) breakpoints_.push_back(t);
  }
  if (model_->hasGravity) gravity_ = gravityLoad(*model_);
  std::sort(breakpoints_.begin(), breakpoints_.end());
  breakpoints_.erase(std::unique(breakpoints_.begin(), breakpoints_.end()), breakpoints_.end());
}

// Lagrange multipliers: constant linear constraints G qdd = 0 (and G q = G qdot = 0 at t=0).
void Dynamics::buildLagrange() {
  const Model& model = *model_;
  const int k = model.lagrangeCount(), n = model.freeSize;
  if (k == 0) return;
  g_ = Eigen::MatrixXd::Zero(k, n);
  int row = 0;
  for (const ConstraintRow& c : model.constraints) {
    if (c.method != BoundaryMethod::Lagrange) continue;
    for (auto [i, v] : c.coeffs)
      if (model.freeIndex[i] >= 0) g_(row, model.freeIndex[i]) += model.freeScale[i] * v;
    ++row;
  }
  y_ = g_.transpose();
  for (int r = 0; r < k; ++r) massFactor_.solveInPlace(y_.col(r));
  const Eigen::MatrixXd S = g_ * y_;
  sInv_ = S.inverse();
}

State Dynamics::initialState() const {
  State s;
  s.q = initialQ_;
  s.qdot = initialQdot_;
  imposeDrives(s);
  return s;
}

DynamicsWorkspace Dynamics::workspace() const {
  DynamicsWorkspace ws;
  const int full = model_->fullSize, n = size();
  ws.full = ws.fullVel = ws.fullForce = ws.y = Eigen::VectorXd::Zero(full);
  ws.rhs = Eigen::VectorXd::Zero(n);
  ws.lambda = ws.lambda2 = Eigen::VectorXd::Zero(model_->lagrangeCount());
  for (const TranslationalJoint& j : joints_) ws.joints.push_back(j.kinematics());
  const int J = static_cast<int>(joints_.size());
  ws.U = constU_;
  ws.Z = Eigen::MatrixXd::Zero(n, J);
  ws.capacitance = Eigen::MatrixXd::Zero(J, J);
  ws.lu = SmallLu(J);
  ws.small = ws.small2 = ws.xiRhs = Eigen::VectorXd::Zero(J);
  ws.qDriven = ws.vDriven = Eigen::VectorXd::Zero(drives_.empty() ? 0 : n);
  ws.driveReaction.assign(drives_.size(), 0.0);
  ws.strain = reserveStrain(*model_);
  return ws;
}

// J2: d = P q + the joints' rows (Eq. 26 / 31-32: each slider point on its deformed rail).
void Dynamics::expand(const Eigen::VectorXd& q, Eigen::VectorXd& full,
                      DynamicsWorkspace& ws) const {
  if (identity_) {  // no support, joint or skew roller: the same numbers, copied at once
    full = q;
    return;
  }
  full.setZero();
  for (const Run& r : runs_) full.segment(r.full, r.length) = r.scale * q.segment(r.free, r.length);
  for (std::size_t k = 0; k < joints_.size(); ++k) joints_[k].expand(q, full, ws.joints[k]);
}

void Dynamics::expandVelocity(const Eigen::VectorXd& qdot, Eigen::VectorXd& fullVel,
                              const DynamicsWorkspace& ws) const {
  if (identity_) {
    fullVel = qdot;
    return;
  }
  fullVel.setZero();
  for (const Run& r : runs_)
    fullVel.segment(r.full, r.length) = r.scale * qdot.segment(r.free, r.length);
  for (std::size_t k = 0; k < joints_.size(); ++k)
    joints_[k].expandVelocity(qdot, fullVel, ws.joints[k]);
}

void Dynamics::expand(const Eigen::VectorXd& q, Eigen::VectorXd& full) const {
  DynamicsWorkspace ws = workspace();
  expand(q, full, ws);
}

Eigen::VectorXd Dynamics::fullVelocity(const Eigen::VectorXd& q,
                                       const Eigen::VectorXd& qdot) const {
  DynamicsWorkspace ws = workspace();
  expand(q, ws.full, ws);
  Eigen::VectorXd v(model_->fullSize);
  expandVelocity(qdot, v, ws);
  return v;
}

void Dynamics::applyJT(const Eigen::VectorXd& F, Eigen::VectorXd& Q,
                       const DynamicsWorkspace& ws) const {
  if (identity_) {
    Q += F;
    return;
  }
  for (const Run& r : runs_) Q.segment(r.free, r.length) += r.scale * F.segment(r.full, r.length);
  for (std::size_t k = 0; k < joints_.size(); ++k) joints_[k].applyJT(F, Q, ws.joints[k]);
}

// J7 (docs/joint-dynamics.md): with each xi eliminated, M(q)'s Schur complement on the other
// coordinates is M1 + sum_j beta_j w_j w_j'; each joint fills w_j's data and z_j = M1^-1 w_j,
// then the capacitance C = diag(1 / beta_j) + W' Z is factored.
void Dynamics::fillSolve(DynamicsWorkspace& ws) const {
  const int J = static_cast<int>(joints_.size());
  for (int k = 0; k < J; ++k) joints_[k].fillSolve(ws.joints[k], massFactor_, ws.Z.col(k));
  for (int a = 0; a < J; ++a) {
    for (int b = 0; b < J; ++b) ws.capacitance(a, b) = joints_[a].wDot(ws.joints[a], ws.Z.col(b));
    ws.capacitance(a, a) += 1.0 / ws.joints[a].beta;
  }
  ws.lu.factor(ws.capacitance);
}

void Dynamics::fillMassColumns(DynamicsWorkspace& ws) const {
  for (std::size_t k = 0; k < joints_.size(); ++k)
    joints_[k].fillColumns(ws.joints[k], ws.U.middleCols(kCols * static_cast<int>(k), kCols));
}

void Dynamics::prepareMass(DynamicsWorkspace& ws) const {
  if (exact_ && !joints_.empty()) fillSolve(ws);
}

void Dynamics::prepareMassColumns(DynamicsWorkspace& ws) const {
  if (exact_ && !joints_.empty()) fillMassColumns(ws);
}

// J7: M(q) x = b with each xi eliminated (its row gives x_xi from the rest), the rest solved
// by Woodbury on M1: x_r = y - Z C^-1 W' y, y = M1^-1 (b_r - sum_j h_j a_j b_xi_j / tau_j).
void Dynamics::solveMass(Eigen::VectorXd& x, DynamicsWorkspace& ws, bool frozen) const {
  const DynamicsWorkspace& w = frozen ? frozen_ : ws;
  const int J = static_cast<int>(joints_.size());
  for (int k = 0; k < J; ++k) ws.xiRhs[k] = joints_[k].eliminateXi(w.joints[k], x);
  massFactor_.solveInPlace(x);
  if (J == 0) return;
  for (int k = 0; k < J; ++k) ws.small[k] = joints_[k].wDot(w.joints[k], x);
  w.lu.solve(ws.small, ws.small2);
  for (int k = 0; k < J; ++k) x -= ws.small2[k] * w.Z.col(k);
  for (int k = 0; k < J; ++k) joints_[k].recoverXi(w.joints[k], ws.xiRhs[k], x);
}

void Dynamics::externalForce(double t, int side, Eigen::VectorXd& f) const {
  f.setZero();
  for (std::size_t l = 0; l < loadVectors_.size(); ++l) {
    const double s = histories_[l]->factor(t, side);
    if (s != 0.0) f += s * loadVectors_[l];
  }
}

bool Dynamics::loadsActive(double t) const {
  for (const DriveTerm& d : drives_)
    if (d.profile->rate(t) != 0.0) return true;
  for (std::size_t l = 0; l < loadVectors_.size(); ++l)
    if (histories_[l]->factor(t) != 0.0 && loadVectors_[l].squaredNorm() > 0.0) return true;
  return false;
}

const EndStop* Dynamics::endStop(int k) const {
  return stops_[k] ? &*stops_[k] : nullptr;
}

int Dynamics::stopSide(int k, const Eigen::VectorXd& q) const {
  return stops_[k] ? stops_[k]->side(q) : 0;
}

double Dynamics::stopForce(int k, const Eigen::VectorXd& q) const {
  return stops_[k] ? stops_[k]->force(q) : 0.0;
}

double Dynamics::stopEnergy(const Eigen::VectorXd& q) const {
  double e = 0.0;
  for (const auto& stop : stops_)
    if (stop && stop->force(q) != 0.0) e += stop->energy(q);
  return e;
}

void Dynamics::inverseMassColumn(int i, const Eigen::VectorXd& q, Eigen::VectorXd& z,
                                 DynamicsWorkspace& ws) const {
  expand(q, ws.full, ws);
  prepareMass(ws);
  z.setZero();
  z[i] = 1.0;
  solveMass(z, ws, !exact_);
}

// Eq. 44 / J5: M(q) qdd = J' (f_ext - f_int - f_pen - M_full Jdot qdot) + f_stop.
double Dynamics::acceleration(double t, int side, const Eigen::VectorXd& q,
                              const Eigen::VectorXd& qdot, Eigen::VectorXd& qdd,
                              DynamicsWorkspace& ws, bool withStops, int* stopsActing,
                              const StopHold* holds) const {
  const Model& m = *model_;
  const bool drive = driven(t, q, qdot, ws);
  const Eigen::VectorXd& Q = drive ? ws.qDriven : q;  // q, qdot with the drives' values at t
  const Eigen::VectorXd& V = drive ? ws.vDriven : qdot;
  expand(Q, ws.full, ws);
  expandVelocity(V, ws.fullVel, ws);
  // f_int = dPi_s/dd (Eq. 39) plus penalty forces.
  ws.fullForce.setZero();
  if (m.solver.linear)
    efgsim::strainEnergy(m, ws.full, true, &ws.fullForce, nullptr);
  else
    internalForce(m, ws.full, &ws.fullForce, ws.strain);
  addPenalty(m, ws.full, &ws.fullForce);
  externalForce(t, side, ws.y);
  const double power = ws.y.dot(ws.fullVel);
  if (gravity_.size() > 0) ws.y += gravity_;  // a potential force: not in the power of W_ext
  ws.y -= ws.fullForce;
  // Exact M(q): the velocity-quadratic force -M_full Jdot qdot (J4).
  if (exact_)
    for (std::size_t k = 0; k < joints_.size(); ++k)
      joints_[k].subtractJdotForce(V[joints_[k].xi()], ws.fullVel, ws.joints[k], ws.y);
  ws.rhs.setZero();
  applyJT(ws.y, ws.rhs, ws);
  int acting = 0;
  if (withStops)
    for (std::size_t k = 0; k < joints_.size(); ++k) {
      const double f = !stops_[k] ? 0.0
                       : holds    ? stops_[k]->force(Q, holds[k])
                                  : stops_[k]->force(Q);
      ws.rhs[joints_[k].xi()] += f;
      acting += f != 0.0;
    }
  if (stopsActing) *stopsActing = acting;
  if (drive) driveRhs(t, ws);
  qdd = ws.rhs;
  prepareMass(ws);
  solveMass(qdd, ws, !exact_);
  if (g_.rows() > 0) {  // project onto G qdd = 0
    ws.lambda.noalias() = g_ * qdd;
    ws.lambda2.noalias() = sInv_ * ws.lambda;
    qdd.noalias() -= y_ * ws.lambda2;
  }
  return drive ? power + driveReactions(t, qdd, ws) : power;
}

double Dynamics::kineticEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const {
  const Eigen::VectorXd v = fullVelocity(q, qdot);
  return 0.5 * v.dot(fullMass_ * v);
}

double Dynamics::strainEnergy(const Eigen::VectorXd& q) const {
  Eigen::VectorXd full(model_->fullSize);
  expand(q, full);
  return efgsim::strainEnergy(*model_, full, model_->solver.linear, nullptr, nullptr);
}

double Dynamics::penaltyEnergy(const Eigen::VectorXd& q) const {
  Eigen::VectorXd full(model_->fullSize);
  expand(q, full);
  return addPenalty(*model_, full, nullptr);
}

double Dynamics::potentialEnergy(const Eigen::VectorXd& q) const {
  Eigen::VectorXd full(model_->fullSize);
  expand(q, full);
  return efgsim::strainEnergy(*model_, full, model_->solver.linear, nullptr, nullptr) +
         addPenalty(*model_, full, nullptr);
}

double Dynamics::mechanicalEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                                  DynamicsWorkspace& ws) const {
  expand(q, ws.full, ws);
  expandVelocity(qdot, ws.fullVel, ws);
  ws.fullForce.noalias() = fullMass_ * ws.fullVel;
  const double kinetic = 0.5 * ws.fullVel.dot(ws.fullForce);
  const double strain = model_->solver.linear
                            ? efgsim::strainEnergy(*model_, ws.full, true, nullptr, nullptr)
                            : internalForce(*model_, ws.full, nullptr, ws.strain);
  return kinetic + strain + addPenalty(*model_, ws.full, nullptr) + stopEnergy(q);
}

double Dynamics::gravityEnergy(const Eigen::VectorXd& q) const {
  if (gravity_.size() == 0) return 0.0;
  Eigen::VectorXd full(model_->fullSize);
  expand(q, full);
  return gravityEnergyOf(full);
}

double Dynamics::gravityEnergyOf(const Eigen::VectorXd& full) const {
  return gravity_.size() == 0 ? 0.0 : -gravity_.dot(full);
}

// ddot = J qdot, dddot = J qdd + Jdot qdot; each joint adds M_full Jdot qdot (J4).
void Dynamics::fullInertiaForce(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                                const Eigen::VectorXd& qdd, Eigen::VectorXd& f) const {
  DynamicsWorkspace ws = workspace();
  expand(q, ws.full, ws);
  expandVelocity(qdot, ws.fullVel, ws);
  expandVelocity(qdd, ws.fullForce, ws);
  f = fullMass_ * ws.fullForce;
  ws.y.setZero();
  for (std::size_t k = 0; k < joints_.size(); ++k)
    joints_[k].subtractJdotForce(qdot[joints_[k].xi()], ws.fullVel, ws.joints[k], ws.y);
  f -= ws.y;
}

double Dynamics::jointResidual(int k, const Eigen::VectorXd& q) const {
  Eigen::VectorXd full(model_->fullSize);
  expand(q, full);
  return joints_[k].residual(q, full);
}

double Dynamics::stopFrequency(const Eigen::VectorXd& q) const {
  DynamicsWorkspace ws = workspace();
  return stopFrequency(q, ws);
}

// omega^2 = k / m_eff with 1 / m_eff = (M(q)^-1)_xixi, the compliance of xi.
double Dynamics::stopFrequency(const Eigen::VectorXd& q, DynamicsWorkspace& ws) const {
  double omega = 0.0;
  expand(q, ws.full, ws);
  prepareMass(ws);
  for (const auto& stop : stops_) {
    if (!stop) continue;
    ws.rhs.setZero();
    ws.rhs[stop->xi()] = 1.0;
    solveMass(ws.rhs, ws, !exact_);
    omega = std::max(omega, stop->frequency(ws.rhs[stop->xi()]));
  }
  return omega;
}

double Dynamics::stopFrequency(int joint, const Eigen::VectorXd& q, DynamicsWorkspace& ws) const {
  const auto& stop = stops_[static_cast<std::size_t>(joint)];
  if (!stop) return 0.0;
  expand(q, ws.full, ws);
  prepareMass(ws);
  ws.rhs.setZero();
  ws.rhs[stop->xi()] = 1.0;
  solveMass(ws.rhs, ws, !exact_);
  return stop->frequency(ws.rhs[stop->xi()]);
}

// Power iteration on M^-1 J' K J with K the tangent of Eq. 39 and of the penalty rows (plus
// the springs of the stops engaged at q, if asked).
double Dynamics::maxEigenvalue(const Eigen::VectorXd& q, int iterations, bool engagedStops) const {
  DynamicsWorkspace ws = workspace();
  expand(q, ws.full, ws);
  prepareMass(ws);
  std::vector<Eigen::Triplet<double>> trip;
  efgsim::strainEnergy(*model_, ws.full, model_->solver.linear, nullptr, &trip);
  for (const ConstraintRow& c : model_->constraints)
    if (c.method == BoundaryMethod::Penalty)
      for (auto [i, v] : c.coeffs)
        for (auto [j, w] : c.coeffs) trip.emplace_back(i, j, c.penalty * v * w);
  Eigen::SparseMatrix<double> K(model_->fullSize, model_->fullSize);
  K.setFromTriplets(trip.begin(), trip.end());
  Eigen::VectorXd x(size()), y(size()), jx(model_->fullSize), kjx(model_->fullSize);
  for (int i = 0; i < size(); ++i) x[i] = 1.0 + 0.37 * std::sin(1.7 * i + 0.3);
  for (const DriveTerm& d : drives_) x[d.k] = 0.0;  // prescribed: no mode of its own
  auto applyK = [&](const Eigen::VectorXd& in, Eigen::VectorXd& out) {
    expandVelocity(in, jx, ws);
    kjx = K * jx;
    out.setZero();
    applyJT(kjx, out, ws);
    for (std::size_t k = 0; k < stops_.size() && engagedStops; ++k)
      if (stops_[k] && stops_[k]->side(q) != 0)
        out[stops_[k]->xi()] += stops_[k]->stiffness() * in[stops_[k]->xi()];
  };
  double lambda = 0.0;
  Eigen::VectorXd kx(size()), mx(size());
  for (int it = 0; it < iterations; ++it) {
    applyK(x, y);
    for (const DriveTerm& d : drives_) y[d.k] = 0.0;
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
  prepareMassColumns(ws);
  const DynamicsWorkspace& w = exact_ ? ws : frozen_;
  Eigen::MatrixXd M = Eigen::MatrixXd(mass0_);
  for (std::size_t k = 0; k < joints_.size(); ++k) {
    const auto W = w.U.middleCols(kCols * static_cast<int>(k), kCols);
    M += W * joints_[k].S() * W.transpose();
  }
  return M;
}

}  // namespace efgsim
