#include "engine/dynamics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "engine/mass_matrix.hpp"
#include "engine/shape_table.hpp"
#include "engine/strain_energy.hpp"

namespace efgsim {
namespace {

// Restriction of a full-numbered sparse matrix to the free unknowns.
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

}  // namespace

Dynamics Dynamics::build(const Model& model) {
  Dynamics dyn;
  dyn.model_ = &model;
  for (const Beam& b : model.beams) {
    if (!(b.rhoA > 0.0))
      throw ModelError("beam." + b.name + ".rhoA", "a dynamic scene needs rhoA > 0 on every beam");
    if (!(b.rhoI > 0.0))
      throw ModelError("beam." + b.name + ".rhoI", "a dynamic scene needs rhoI > 0 on every beam");
  }
  dyn.mass_ = restrictToFree(massMatrix(model), model);
  if (!dyn.massFactor_.factor(dyn.mass_))
    throw ModelError("beam", "the mass matrix is not positive definite");
  // Loads: one vector per load with a unit factor, restricted to the free unknowns.
  ShapeEval e;
  for (const LoadSpec& l : model.loads) {
    Eigen::VectorXd full = Eigen::VectorXd::Zero(model.fullSize);
    const Beam& b = model.beams[l.beam];
    if (l.kind == LoadSpec::Kind::Point) {
      e.reserve(b.shape->maxSupport());
      b.shape->evaluate(l.at, e);
      for (std::size_t k = 0; k < e.size(); ++k) {
        const int i = b.offset + 3 * e.index[k];
        full[i] += e.N[k] * l.force.x();
        full[i + 1] += e.N[k] * l.force.y();
        full[i + 2] += e.N[k] * l.moment;
      }
    } else {
      const ShapeTable& t = *b.bending;
      for (int g = 0; g < t.points(); ++g)
        for (int k = t.start[g]; k < t.start[g + 1]; ++k) {
          const int i = b.offset + 3 * t.index[k];
          const double wN = t.weight[g] * t.N[k];
          full[i] += wN * l.q.x();
          full[i + 1] += wN * l.q.y();
          full[i + 2] += wN * l.m;
        }
    }
    Eigen::VectorXd free = Eigen::VectorXd::Zero(model.freeSize);
    for (int i = 0; i < model.fullSize; ++i)
      if (model.freeIndex[i] >= 0) free[model.freeIndex[i]] = full[i];
    dyn.loadVectors_.push_back(std::move(free));
    dyn.histories_.push_back(&l.history);
    for (double t : l.history.breakpoints()) dyn.breakpoints_.push_back(t);
  }
  std::sort(dyn.breakpoints_.begin(), dyn.breakpoints_.end());
  dyn.breakpoints_.erase(std::unique(dyn.breakpoints_.begin(), dyn.breakpoints_.end()),
                         dyn.breakpoints_.end());
  // Lagrange multipliers: constant linear constraints G qdd = 0 (and G q = G qdot = 0 at t=0).
  const int k = model.lagrangeCount();
  if (k > 0) {
    dyn.g_ = Eigen::MatrixXd::Zero(k, model.freeSize);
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
  ws.full = Eigen::VectorXd::Zero(model_->fullSize);
  ws.fullForce = Eigen::VectorXd::Zero(model_->fullSize);
  ws.rhs = Eigen::VectorXd::Zero(size());
  ws.lambda = Eigen::VectorXd::Zero(model_->lagrangeCount());
  ws.lambda2 = ws.lambda;
  return ws;
}

void Dynamics::expand(const Eigen::VectorXd& q, Eigen::VectorXd& full) const {
  for (int i = 0; i < model_->fullSize; ++i) {
    const int f = model_->freeIndex[i];
    full[i] = f >= 0 ? q[f] : 0.0;
  }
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

double Dynamics::acceleration(double t, int side, const Eigen::VectorXd& q,
                              const Eigen::VectorXd& qdot, Eigen::VectorXd& qdd,
                              DynamicsWorkspace& ws) const {
  // Eq. 44: M Zdot = f - K(D), here f_int = dPi_s/dd (Eq. 39) plus penalty forces.
  expand(q, ws.full);
  ws.fullForce.setZero();
  strainEnergy(*model_, ws.full, false, &ws.fullForce, nullptr);
  addPenalty(*model_, ws.full, &ws.fullForce);
  externalForce(t, side, ws.rhs);
  const double power = ws.rhs.dot(qdot);
  for (int i = 0; i < model_->fullSize; ++i) {
    const int f = model_->freeIndex[i];
    if (f >= 0) ws.rhs[f] -= ws.fullForce[i];
  }
  qdd = ws.rhs;
  massFactor_.solveInPlace(qdd);
  if (g_.rows() > 0) {  // project onto G qdd = 0
    ws.lambda.noalias() = g_ * qdd;
    ws.lambda2.noalias() = sInv_ * ws.lambda;
    qdd.noalias() -= y_ * ws.lambda2;
  }
  return power;
}

double Dynamics::kineticEnergy(const Eigen::VectorXd& qdot) const {
  return 0.5 * qdot.dot(mass_ * qdot);
}

double Dynamics::potentialEnergy(const Eigen::VectorXd& q) const {
  Eigen::VectorXd full(model_->fullSize);
  expand(q, full);
  return strainEnergy(*model_, full, false, nullptr, nullptr) + addPenalty(*model_, full, nullptr);
}

double Dynamics::maxEigenvalue(const Eigen::VectorXd& q, int iterations) const {
  Eigen::VectorXd full(model_->fullSize);
  expand(q, full);
  std::vector<Eigen::Triplet<double>> trip;
  strainEnergy(*model_, full, false, nullptr, &trip);
  for (const ConstraintRow& c : model_->constraints)
    if (c.method == BoundaryMethod::Penalty)
      for (auto [i, v] : c.coeffs)
        for (auto [j, w] : c.coeffs) trip.emplace_back(i, j, c.penalty * v * w);
  Eigen::SparseMatrix<double> Kfull(model_->fullSize, model_->fullSize);
  Kfull.setFromTriplets(trip.begin(), trip.end());
  const Eigen::SparseMatrix<double> K = restrictToFree(Kfull, *model_);
  // Power iteration on M^-1 K from a rough vector; the Rayleigh quotient x'Kx / x'Mx.
  Eigen::VectorXd x(size());
  for (int i = 0; i < size(); ++i) x[i] = 1.0 + 0.37 * std::sin(1.7 * i + 0.3);
  double lambda = 0.0;
  Eigen::VectorXd y(size());
  for (int it = 0; it < iterations; ++it) {
    y = K * x;
    massFactor_.solveInPlace(y);
    if (g_.rows() > 0) y -= y_ * (sInv_ * (g_ * y));
    const double n = y.norm();
    if (!(n > 0.0)) return 0.0;
    x = y / n;
    lambda = x.dot(K * x) / x.dot(mass_ * x);
  }
  return lambda;
}

}  // namespace efgsim
