#pragma once
// Equations of motion in the generalized coordinates q (paper Eq. 42/44):
//   M(q) qdd = J^T (f_ext(t) - f_int(d) - f_pen(d) - M_full Jdot qdot) + f_stop(xi),
// with d = d(q) the full parameter vector and J = dd/dq. Without joints J is a constant
// selection, M is constant and factored once (banded LDL^T), never inverted. A translational
// joint makes the slider point's parameters depend on xi and the rail's parameters (Eq. 31-32):
// then M(q) = J^T M_full J is not constant (the paper says it is; see docs/joint-dynamics.md).
// It is a constant matrix M1 plus a rank-two term per joint; with each xi eliminated first,
// a rank-one term per joint remains, solved exactly with the Sherman-Morrison-Woodbury
// identity on top of M1's factor (docs/joint-dynamics.md, J6-J7). Each joint's part of the
// map d(q), of J and of the low-rank term is in its own file (translational_joint.hpp), its
// end stop in end_stop.hpp; this class composes them.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <optional>
#include <vector>

#include "engine/banded_ldlt.hpp"
#include "engine/end_stop.hpp"
#include "engine/model.hpp"
#include "engine/small_lu.hpp"
#include "engine/strain_force.hpp"
#include "engine/translational_joint.hpp"

namespace efgsim {

struct State {
  double t = 0.0;        // time [time]
  long step = 0;         // completed steps
  Eigen::VectorXd q;     // generalized coordinates: free parameters, then xi per joint
  Eigen::VectorXd qdot;  // their rates
  double work = 0.0;     // W_ext, work of the external loads since t = 0 [energy]
};

// Scratch space of one right-hand-side evaluation, allocated once. Nothing in it outlives an
// evaluation or decides anything for its caller.
struct DynamicsWorkspace {
  Eigen::VectorXd full, fullVel, fullForce, rhs, lambda, lambda2, y;
  std::vector<JointKinematics> joints;
  Eigen::MatrixXd U;                     // the dense form's columns (J6; n x 5 per joint)
  Eigen::MatrixXd Z;                     // z_j = M1^-1 w_j (J7; n x 1 per joint)
  Eigen::MatrixXd capacitance;           // diag(1 / beta_j) + W' Z (J7; joints x joints, SPD)
  SmallLu lu;                            // of the capacitance (engine/small_lu.hpp)
  Eigen::VectorXd small, small2, xiRhs;  // per joint
  Eigen::VectorXd qDriven, vDriven;      // q, qdot with the drives' values at t (engine/drive.hpp)
  std::vector<double> driveReaction;     // per drive, of the last acceleration() [force or moment]
  StrainWorkspace strain;                // the force integral's arrays (engine/strain_force.hpp)
};

// Scratch space of Dynamics::iterationMatrix, allocated once.
struct TangentWorkspace {
  Eigen::MatrixXd K;             // K_full: the beams' and penalty rows' tangent (dense)
  Eigen::MatrixXd J, KJ;         // with joints: J = dd/dq (full x n) and K J
  Eigen::MatrixXd W;             // with joints: a block of U times S_j (n x 5)
  Eigen::VectorXd unit, column;  // with joints: e_c and J e_c
};

class Dynamics {
 public:
  // Throws ModelError if a beam has no mass (rhoA or rhoI not positive). The Dynamics owns its
  // Model (shared with whoever else holds it): a Dynamics never outlives what it refers to.
  static Dynamics build(std::shared_ptr<const Model> model);
  static Dynamics build(Model model);

  const Model& model() const { return *model_; }
  const std::shared_ptr<const Model>& sharedModel() const { return model_; }
  int size() const { return model_->freeSize; }
  State initialState() const;
  DynamicsWorkspace workspace() const;

  // qdd from (t, q, qdot); returns the external power f_ext(t) . ddot plus the drives' power
  // R g'(t). The drives' coordinates of q, qdot are ignored: their values at t are used, and
  // qdd gets g''(t) / w there (engine/drive.hpp); ws.driveReaction their reactions R. `side`
  // resolves load jumps at exactly t (see LoadHistory::factor). With `stopsActing`, sets it to the
  // number of end stops that push at q. `holds` (one per joint, or null: all Auto) holds the end
  // stops in a phase (engine/end_stop.hpp). Allocates nothing.
  double acceleration(double t, int side, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                      Eigen::VectorXd& qdd, DynamicsWorkspace& ws, bool withStops = true,
                      int* stopsActing = nullptr, const StopHold* holds = nullptr) const;

  // Sets the drives' coordinates of s to their values at s.t (after a step: they are carried,
  // never integrated).
  void imposeDrives(State& s) const;
  // sum 1/2 M_kk (g'_max / w)^2 over the drives: the scale of the kinetic energy the drives
  // give their own coordinates [energy]; 0 without drives.
  double driveEnergyScale() const;

  // z = M(q)^-1 e_i for generalized coordinate i (for a joint's xi: the direction in which its
  // stop force accelerates q).
  void inverseMassColumn(int i, const Eigen::VectorXd& q, Eigen::VectorXd& z,
                         DynamicsWorkspace& ws) const;

  // d(q), with the slider points on their rails; fills ws.joints. Allocates nothing.
  void expand(const Eigen::VectorXd& q, Eigen::VectorXd& full, DynamicsWorkspace& ws) const;
  // ddot = J qdot; needs expand() on the same workspace first.
  void expandVelocity(const Eigen::VectorXd& qdot, Eigen::VectorXd& fullVel,
                      const DynamicsWorkspace& ws) const;
  // Convenience forms that allocate (outputs, tests).
  void expand(const Eigen::VectorXd& q, Eigen::VectorXd& full) const;
  Eigen::VectorXd fullVelocity(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const;

  // External load on the full parameters at time t (gravity not included).
  void externalForce(double t, int side, Eigen::VectorXd& f) const;
  // Gravity (engine/loads.hpp, gravityLoad): a constant potential force, not in W_ext.
  bool hasGravity() const { return model_->hasGravity; }
  const Eigen::VectorXd& gravityForce() const { return gravity_; }  // empty without gravity
  // E_gravity = -f_g . d, zero in the reference configuration; 0 without gravity.
  double gravityEnergy(const Eigen::VectorXd& q) const;
  double gravityEnergyOf(const Eigen::VectorXd& full) const;  // from d; allocates nothing
  // M_full (J qdd + Jdot qdot): the inertia forces on the full parameters at (q, qdot, qdd),
  // with the exact Jdot qdot of the joints (engine/reactions.cpp).
  void fullInertiaForce(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                        const Eigen::VectorXd& qdd, Eigen::VectorXd& f) const;
  // A load acts at t, or a drive moves (does work).
  bool loadsActive(double t) const;

  double kineticEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot) const;
  // E_strain, the beams' strain energy Pi_s(d(q)) (Eq. 39).
  double strainEnergy(const Eigen::VectorXd& q) const;
  // E_penalty, the energy alpha/2 g^2 stored in the penalty supports.
  double penaltyEnergy(const Eigen::VectorXd& q) const;
  // E_strain + E_penalty (the end stops not included).
  double potentialEnergy(const Eigen::VectorXd& q) const;
  // E_kin + E_strain + E_penalty + E_stop at (q, qdot) (Eq. 38, 39); allocates nothing.
  double mechanicalEnergy(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                          DynamicsWorkspace& ws) const;

  // Joint k's end stop, or null if it has none (engine/end_stop.hpp).
  const EndStop* endStop(int joint) const;
  // Energy in the end-stop springs, and the force of joint j's stop on xi (+ pushes s up).
  double stopEnergy(const Eigen::VectorXd& q) const;
  double stopForce(int joint, const Eigen::VectorXd& q) const;
  // +1 engaged at the rail's end, -1 at its start, 0 free (or no stop).
  int stopSide(int joint, const Eigen::VectorXd& q) const;
  // Largest angular frequency of an end-stop spring, sqrt(k (M^-1)_xixi), over the joints.
  double stopFrequency(const Eigen::VectorXd& q) const;
  double stopFrequency(const Eigen::VectorXd& q, DynamicsWorkspace& ws) const;  // no allocation
  // The same for joint k's stop alone (0 if it has none); no allocation.
  double stopFrequency(int joint, const Eigen::VectorXd& q, DynamicsWorkspace& ws) const;
  // |r_M(x_B^M) - r_N(x_B^N + xi)|, the constraint residual of Eq. 26 [length].
  double jointResidual(int joint, const Eigen::VectorXd& q) const;

  // Load discontinuities and kinks in time, sorted.
  const std::vector<double>& breakpoints() const { return breakpoints_; }

  // Largest omega^2 of M^-1 J' K J at state q (power iteration), for the RK stability limit
  // (engine/step_limit.hpp). The springs of engaged end stops are added only if asked: the
  // simulator integrates an engaged stop in sub-steps, never with the base step.
  double maxEigenvalue(const Eigen::VectorXd& q, int iterations = 300,
                       bool engagedStops = false) const;

  // The iteration matrix of an implicit step, S = M(q) + cK K(q) (dense, n x n;
  // engine/iteration_matrix.cpp): M(q) as acceleration() solves with it, K = J' (K_s + K_pen) J
  // (the analytic tangent of Eq. 39 and of the penalty rows, through the joints' J at q) plus
  // k on xi for each end stop engaged at q. The drives' rows and columns hold M's identity
  // only (their coordinates are prescribed). `q` with the drives' values. No allocation after
  // the first call with a workspace from tangentWorkspace().
  void iterationMatrix(const Eigen::VectorXd& q, double cK, Eigen::MatrixXd& S,
                       TangentWorkspace& tw, DynamicsWorkspace& ws) const;
  TangentWorkspace tangentWorkspace() const;
  // y = M(q) x, with the M acceleration() solves with; no allocation.
  void massTimes(const Eigen::VectorXd& q, const Eigen::VectorXd& x, Eigen::VectorXd& y,
                 DynamicsWorkspace& ws) const;
  // Per generalized coordinate: 1 if it is a rotation [rad], 0 if a length (a sliding
  // coordinate is a length).
  std::vector<char> rotationCoordinates() const;
  // The Lagrange-multiplier supports' rows (0: none).
  int lagrangeRows() const { return static_cast<int>(g_.rows()); }

  // The generalized mass matrix as implemented (dense; for tests and diagnostics).
  Eigen::MatrixXd generalizedMass(const Eigen::VectorXd& q) const;
  const Eigen::SparseMatrix<double>& fullMass() const { return fullMass_; }
  // Half-bandwidth of the factored constant part of the mass matrix (the solve costs O(n b)).
  int massHalfBandwidth() const { return massFactor_.halfBandwidth(); }
  bool exactJointMass() const { return exact_; }

 private:
  void buildMass();
  void buildJointSolve(const Eigen::SparseMatrix<double>& mass1);
  void buildLoads();
  void buildLagrange();
  void buildDrives();
  // The drives' values at t in ws.qDriven, ws.vDriven (copies of q, qdot); false without drives.
  bool driven(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
              DynamicsWorkspace& ws) const;
  // The drives' part of the right-hand side before the solve, and their reactions after it.
  void driveRhs(double t, DynamicsWorkspace& ws) const;
  double driveReactions(double t, const Eigen::VectorXd& qdd, DynamicsWorkspace& ws) const;
  // Q = J^T F for a force F on the full parameters (adds into Q).
  void applyJT(const Eigen::VectorXd& F, Eigen::VectorXd& Q, const DynamicsWorkspace& ws) const;
  // x = M(q)^-1 b, in place.
  void solveMass(Eigen::VectorXd& x, DynamicsWorkspace& ws, bool frozen) const;
  void fillSolve(DynamicsWorkspace& ws) const;
  void fillMassColumns(DynamicsWorkspace& ws) const;
  // The data solveMass needs for M(q) in ws: expand(q) first (the constant-M option keeps
  // frozen_).
  void prepareMass(DynamicsWorkspace& ws) const;
  // The columns U of the dense form M(q) = M0 + sum U_j S_j U_j' (J6) in ws: expand(q) first.
  void prepareMassColumns(DynamicsWorkspace& ws) const;

  std::shared_ptr<const Model> model_;
  Eigen::VectorXd initialQ_;     // q at t = 0: 0, or the static start's equilibrium
  Eigen::VectorXd initialQdot_;  // qdot at t = 0: 0, or [initial]'s rigid motion
  bool exact_ = true;
  bool identity_ = false;  // d = q: every parameter free, unscaled, and no joint
  // P as runs: full[full + k] = scale q[free + k] for k < length (consecutive free
  // parameters with one scale); the other entries of d are zero in P q.
  struct Run {
    int full = 0, free = 0, length = 0;
    double scale = 1.0;
  };
  std::vector<Run> runs_;
  Eigen::SparseMatrix<double> fullMass_;  // full x full
  Eigen::SparseMatrix<double> mass0_;     // q x q: the constant part (+ mu at each xi)
  BandedLdlt massFactor_;  // of M1 = M0 - sum_j c_j m_j^-1 c_j' (J7; M0 without joints)
  std::vector<TranslationalJoint> joints_;     // the elimination map's joint parts, in order
  std::vector<std::optional<EndStop>> stops_;  // per joint
  Eigen::MatrixXd constU_;    // the constant columns of U (c_x, c_y, e_xi per joint)
  DynamicsWorkspace frozen_;  // the constant-M option: the mass data at q0
  std::vector<Eigen::VectorXd> loadVectors_;  // unit-factor load on the full parameters
  Eigen::VectorXd gravity_;                   // f_g on the full parameters, or empty
  std::vector<const LoadHistory*> histories_;
  std::vector<double> breakpoints_;
  // Per drive: its coordinate k and weight w, and M's column k as built (before the row and
  // column of k were replaced by the identity in the factored M0): M_fk, M_kk.
  struct DriveTerm {
    int k = 0;
    double w = 1.0;
    const DriveProfile* profile = nullptr;
    std::vector<std::pair<int, double>> column;  // (i, M_ik), i != k
    double diagonal = 0.0;
  };
  std::vector<DriveTerm> drives_;
  // Lagrange rows G (k x n), Y = M^-1 G^T and S^-1 = (G M^-1 G^T)^-1: qdd = a0 - Y S^-1 G a0.
  Eigen::MatrixXd g_, y_, sInv_;
};

}  // namespace efgsim
