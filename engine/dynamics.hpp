#pragma once
// Equations of motion in the generalized coordinates q (paper Eq. 42/44):
//   M(q) qdd = J^T (f_ext(t) - f_int(d) - f_pen(d) - M_full Jdot qdot) + f_stop(xi),
// with d = d(q) the full parameter vector and J = dd/dq. Without joints J is a constant
// selection, M is constant and factored once (banded LDL^T), never inverted. A translational
// joint makes the slider point's parameters depend on xi and the rail's parameters (Eq. 31-32):
// then M(q) = J^T M_full J is not constant (the paper says it is; see docs/joint-dynamics.md).
// It differs from a constant matrix by a low-rank term, solved exactly with the
// Sherman-Morrison-Woodbury identity on top of the constant factor.
#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <vector>

#include "engine/banded_ldlt.hpp"
#include "engine/model.hpp"

namespace efgsim {

struct State {
  double t = 0.0;        // time [time]
  long step = 0;         // completed steps
  Eigen::VectorXd q;     // generalized coordinates: free parameters, then xi per joint
  Eigen::VectorXd qdot;  // their rates
  double work = 0.0;     // W_ext, work of the external loads since t = 0 [energy]
};

// The rail's shape functions at the slider point, and the rail axis's tangent and curvature
// there: r_N'(s) = e_N + sum N_i' d_i, r_N''(s) = sum N_i'' d_i (global components).
struct JointKinematics {
  ShapeEval rail;
  double s = 0.0;  // x_B^N + xi [length]
  Eigen::Vector2d tangent = Eigen::Vector2d::Zero();
  Eigen::Vector2d curvature = Eigen::Vector2d::Zero();
};

// Scratch space of one right-hand-side evaluation, allocated once.
struct DynamicsWorkspace {
  Eigen::VectorXd full, fullVel, fullForce, rhs, lambda, lambda2, y;
  std::vector<JointKinematics> joints;
  Eigen::MatrixXd U, Z;         // Woodbury columns and M0^-1 U (n x 5 per joint)
  Eigen::MatrixXd capacitance;  // S^-1 + U' Z
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  Eigen::VectorXd small, small2;
  long stopHits = 0;  // evaluations in which an end stop pushed (the simulator's stiffness check)
};

class Dynamics {
public:
  // Throws ModelError if a beam has no mass (rhoA or rhoI not positive).
  static Dynamics build(const Model& model);

  const Model& model() const { return *model_; }
  int size() const { return model_->freeSize; }
  State initialState() const;
  DynamicsWorkspace workspace() const;

  // qdd from (t, q, qdot); returns the external power f_ext(t) . ddot. `side` resolves load
  // jumps at exactly t (see LoadHistory::factor). Counts ws.stopHits if an end stop acts at
  // q. Allocates nothing.
  double acceleration(double t, int side, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                      Eigen::VectorXd& qdd, DynamicsWorkspace& ws, bool withStops = true) const;

  // z = M(q)^-1 e_xi for joint k (the direction in which the stop force accelerates q).
  void stopDirection(int joint, const Eigen::VectorXd& q, Eigen::VectorXd& z,
                     DynamicsWorkspace& ws) const;
  // Engagement boundaries of joint k's stops in terms of xi: engaged below lo or above hi.
  std::pair<double, double> stopBounds(int joint) const;

  // d(q), with the slider points on their rails; fills ws.joints. Allocates nothing.
  void expand(const Eigen::VectorXd& q, Eigen::VectorXd& full, DynamicsWorkspace& ws) const;
  // ddot = J qdot; needs expand() on the same workspace first.
  void expandVelocity(const Eigen::VectorXd& qdot, Eigen::VectorXd& fullVel,
                      const DynamicsWorkspace& ws) const;
  // Convenience forms that allocate (outputs, tests).
  void expand(const Eigen::VectorXd& q, Eigen::VectorXd& full) const;
  Eigen::VectorXd fullVelocity(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const;

  // External load on the full parameters at time t.
  void externalForce(double t, int side, Eigen::VectorXd& f) const;
  bool loadsActive(double t) const;

  double kineticEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const;
  // Strain energy of the beams plus the energy stored in penalty constraints.
  double potentialEnergy(const Eigen::VectorXd& q) const;
  // E_kin + E_strain + E_penalty + E_stop at (q, qdot) (Eq. 38, 39); allocates nothing.
  double mechanicalEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                          DynamicsWorkspace& ws) const;
  // Energy in the end-stop springs, and the force of joint j's stop on xi (+ pushes s up).
  double stopEnergy(const Eigen::VectorXd& q) const;
  double stopForce(int joint, const Eigen::VectorXd& q) const;
  // +1 engaged at the rail's end, -1 at its start, 0 free.
  int stopSide(int joint, const Eigen::VectorXd& q) const;
  // Signed distance of the slider from the nearer engagement boundary (negative: engaged).
  double stopClearance(int joint, const Eigen::VectorXd& q) const;
  // Largest angular frequency of an end-stop spring, sqrt(k (M^-1)_xixi), over the joints.
  double stopFrequency(const Eigen::VectorXd& q) const;
  double stopFrequency(const Eigen::VectorXd& q, DynamicsWorkspace& ws) const;  // no allocation
  // |r_M(x_B^M) - r_N(x_B^N + xi)|, the constraint residual of Eq. 26 [length].
  double jointResidual(int joint, const Eigen::VectorXd& q) const;

  // Load discontinuities and kinks in time, sorted.
  const std::vector<double>& breakpoints() const { return breakpoints_; }

  // Largest omega^2 of M^-1 J' K J at state q (power iteration), for the RK stability limit
  // (engine/step_limit.hpp). The springs of engaged end stops are added only if asked: the
  // simulator integrates an engaged stop in sub-steps, never with the base step.
  double maxEigenvalue(const Eigen::VectorXd& q, int iterations = 300,
                       bool engagedStops = false) const;

  // The generalized mass matrix as implemented (dense; for tests and diagnostics).
  Eigen::MatrixXd generalizedMass(const Eigen::VectorXd& q) const;
  const Eigen::SparseMatrix<double>& fullMass() const { return fullMass_; }
  // Half-bandwidth of the factored constant part of the mass matrix (the solve costs O(n b)).
  int massHalfBandwidth() const { return massFactor_.halfBandwidth(); }
  bool exactJointMass() const { return exact_; }

private:
  // Q = J^T F for a force F on the full parameters (adds into Q).
  void applyJT(const Eigen::VectorXd& F, Eigen::VectorXd& Q, const DynamicsWorkspace& ws) const;
  // x = M(q)^-1 b, in place.
  void solveMass(Eigen::VectorXd& x, DynamicsWorkspace& ws, bool frozen) const;
  void fillWoodbury(DynamicsWorkspace& ws) const;

  struct JointData {
    std::vector<std::pair<int, double>> colU, colV;  // M_full(:, u_k), M_full(:, v_k)
    Eigen::Matrix2d mkk = Eigen::Matrix2d::Zero();   // M_full at (u_k, v_k) x (u_k, v_k)
    double mu = 1.0;  // added to M0 at xi so that M0 is invertible, removed in the update
    Eigen::Vector2d X0 = Eigen::Vector2d::Zero();    // reference position of the slider point
    Eigen::Vector2d railStart = Eigen::Vector2d::Zero(), railAxis = Eigen::Vector2d::Zero();
    int railLo = 0, railHi = 0;  // range of the rail's free parameters among the coordinates
  };

  const Model* model_ = nullptr;
  bool exact_ = true;
  Eigen::SparseMatrix<double> fullMass_;  // full x full
  Eigen::SparseMatrix<double> mass0_;     // q x q: the constant part (+ mu at each xi)
  BandedLdlt massFactor_;
  std::vector<JointData> joints_;
  Eigen::MatrixXd constZ_;  // M0^-1 of the constant Woodbury columns (c_x, c_y, e_xi per joint)
  Eigen::MatrixXd constU_;
  DynamicsWorkspace frozen_;  // the constant-M option: the Woodbury data at q0
  std::vector<Eigen::VectorXd> loadVectors_;  // unit-factor load on the full parameters
  std::vector<const LoadHistory*> histories_;
  std::vector<double> breakpoints_;
  // Lagrange rows G (k x n), Y = M^-1 G^T and S^-1 = (G M^-1 G^T)^-1: qdd = a0 - Y S^-1 G a0.
  Eigen::MatrixXd g_, y_, sInv_;
};

}  // namespace efgsim
