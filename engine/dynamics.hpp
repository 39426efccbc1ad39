#pragma once
// Equations of motion of the free unknowns (paper Eq. 42/44 without the joint):
//   M qdd = f_ext(t) - f_int(q) - f_pen(q),  with Lagrange constraints G qdd = 0 if any.
// Displacements are in the fixed global frame, so M is constant and there are no
// velocity-quadratic terms: M is factored once (banded LDL^T) and never inverted.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "engine/banded_ldlt.hpp"
#include "engine/model.hpp"

namespace efgsim {

struct State {
  double t = 0.0;        // time [time]
  long step = 0;         // completed steps
  Eigen::VectorXd q;     // free unknowns [length, rad]
  Eigen::VectorXd qdot;  // their rates [length/time, rad/time]
  double work = 0.0;     // W_ext, work of the external loads since t = 0 [energy]
};

// Scratch space of one right-hand-side evaluation, allocated once.
struct DynamicsWorkspace {
  Eigen::VectorXd full, fullForce, rhs, lambda, lambda2;
};

class Dynamics {
public:
  // Throws ModelError if a beam has no mass (rhoA or rhoI not positive).
  static Dynamics build(const Model& model);

  const Model& model() const { return *model_; }
  int size() const { return model_->freeSize; }
  State initialState() const;
  DynamicsWorkspace workspace() const;

  // qdd from (t, q, qdot); returns the external power f_ext(t) . qdot. `side` resolves load
  // jumps at exactly t (see LoadHistory::factor). Allocates nothing.
  double acceleration(double t, int side, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                      Eigen::VectorXd& qdd, DynamicsWorkspace& ws) const;

  // External load on the free unknowns at time t.
  void externalForce(double t, int side, Eigen::VectorXd& f) const;

  // True if some load has a nonzero factor at t.
  bool loadsActive(double t) const;

  // Full parameter vector from the free unknowns (fixed parameters are zero).
  void expand(const Eigen::VectorXd& q, Eigen::VectorXd& full) const;

  double kineticEnergy(const Eigen::VectorXd& qdot) const;
  // Strain energy of the beams plus the energy stored in penalty constraints.
  double potentialEnergy(const Eigen::VectorXd& q) const;

  // Load discontinuities and kinks in time, sorted.
  const std::vector<double>& breakpoints() const { return breakpoints_; }

  // Largest omega^2 of M^-1 K at state q (power iteration), for the RK stability limit.
  double maxEigenvalue(const Eigen::VectorXd& q, int iterations = 300) const;

  const Eigen::SparseMatrix<double>& mass() const { return mass_; }

private:
  const Model* model_ = nullptr;
  Eigen::SparseMatrix<double> mass_;  // free x free
  BandedLdlt massFactor_;
  std::vector<Eigen::VectorXd> loadVectors_;  // unit-factor load on the free unknowns
  std::vector<const LoadHistory*> histories_;
  std::vector<double> breakpoints_;
  // Lagrange rows G (k x n), Y = M^-1 G^T and S^-1 = (G M^-1 G^T)^-1: qdd = a0 - Y S^-1 G a0.
  Eigen::MatrixXd g_, y_, sInv_;
};

}  // namespace efgsim
