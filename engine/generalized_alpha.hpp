#pragma once
// The generalized-alpha method (Chung and Hulbert, J. Appl. Mech. 60 (1993) 371-375) for the
// equations of motion M(q) qdd = Q(t, q, qdot) of Dynamics::acceleration, in the form of
// Arnold and Bruls (Multibody Syst. Dyn. 18 (2007) 185-202): the equations hold at t_{n+1},
// and an algorithmic acceleration a carries the method's memory,
//   (1 - alpha_m) a_{n+1} + alpha_m a_n = (1 - alpha_f) qdd_{n+1} + alpha_f qdd_n,
//   q_{n+1} = q_n + h qdot_n + h^2 ((1/2 - beta) a_n + beta a_{n+1}),
//   qdot_{n+1} = qdot_n + h ((1 - gamma) a_n + gamma a_{n+1}).
// On a linear problem it is Chung and Hulbert's method (the same amplification matrix);
// rho_inf = 1 gives alpha_m = alpha_f = 1/2, gamma = 1/2, beta = 1/4: the trapezoidal rule,
// which conserves the energy of a linear undamped system exactly.
//
// The unknown is qdd_{n+1} = x. q and qdot follow from it with dq/dx = beta' h^2,
// dqdot/dx = gamma' h (beta' = beta (1 - alpha_f) / (1 - alpha_m), gamma' likewise), and
// Newton solves R(x) = x - A(t_{n+1}, q(x), qdot(x)) = 0 with A = M^-1 Q the acceleration of
// the explicit integrators (one evaluation per iteration: joints with the exact M(q), drives,
// end stops, gravity, penalty supports, all as for RK4). Its Jacobian is
// I - beta' h^2 dA/dq - gamma' h dA/dqdot ~ M^-1 (M + beta' h^2 K): K is the analytic tangent
// of the beams (Eq. 39, reissner_beam), the penalty rows and the springs of engaged end stops,
// carried through the joints' J (Dynamics::iterationMatrix). A Newton correction is then
//   (M + beta' h^2 K) dx = -M R.
// What K leaves out (the joints' dJ/dxi' f, dM/dq x and the velocity-quadratic forces'
// dependence on qdot, docs/joint-dynamics.md) only slows the convergence; the solution is the
// same, as R is exact.
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "engine/dynamics.hpp"

namespace efgsim {

// Chung and Hulbert's parameters for a spectral radius rho_inf in [0, 1] at omega h -> inf:
// alpha_m = (2 rho - 1) / (rho + 1), alpha_f = rho / (rho + 1),
// gamma = 1/2 - alpha_m + alpha_f, beta = (1 - alpha_m + alpha_f)^2 / 4.
struct AlphaCoefficients {
  double alphaM = 0.0, alphaF = 0.0, beta = 0.0, gamma = 0.0;
};
AlphaCoefficients alphaCoefficients(double rhoInf);

// What the implicit steps did, summed over a run.
struct NewtonCounts {
  long steps = 0;           // implicit steps (a step split at a load jump or landing counts each)
  long iterations = 0;      // Newton iterations
  long residuals = 0;       // evaluations of R (each one of Dynamics::acceleration)
  long tangents = 0;        // assemblies of M + beta' h^2 K
  long factorizations = 0;  // LU factorizations of it
  long halvings = 0;        // steps redone as two halves after a Newton failure
};

// Where the iteration matrix in use was assembled: the iterate q and the step h (empty q:
// none). Modified Newton keeps a factor across steps; a run restored from this point
// assembles the same one (GeneralizedAlpha::restoreTangent), so it continues bit for bit.
struct TangentPoint {
  Eigen::VectorXd q;
  double h = 0.0;  // [time]
};

// Where and why Newton gave up.
struct NewtonFailure {
  double t = 0.0;           // the time the step was to reach [time]
  int iterations = 0;       // iterations made
  double residual = 0.0;    // the residual's error at the last iterate (see scales())
  double correction = 0.0;  // the last correction's
  double tolerance = 0.0;   // solver.tolerance
  std::string reason;       // "did not converge", "diverged", "the iteration matrix is singular"
};

class GeneralizedAlpha {
 public:
  // Shares the Dynamics. spec: rhoInf, tolerance, maxIterations, newtonUpdate. Throws
  // ModelError("solver.integrator") for what it does not integrate (Lagrange supports).
  GeneralizedAlpha(std::shared_ptr<const Dynamics> dynamics, const SolverSpec& spec);

  const AlphaCoefficients& coefficients() const { return c_; }
  // Modified Newton refreshes the iteration matrix when an iteration reduced the error by less
  // than this factor. Measured on the spaghetti at dt = 1e-2: 0.25 gives 5.3 iterations and 0.04
  // factorizations per step (46.9k steps/s), 0.1 gives 4.4 and 0.075 (51.1k), 0.05 gives 3.9 and
  // 0.12 (41.6k).
  static constexpr double kSlowContraction = 0.1;

  // One step from s to t1 in place (t = t1 exactly, q, qdot, work; s.step untouched). `alpha`
  // is the algorithmic acceleration a_n of s (in: of s, or empty to start with a = qdd at s;
  // out: of the new state). `afterJump`: a load jumps at s.t, the step starts after it.
  // Returns false if Newton failed (s is then unchanged; failure() says where). Allocates
  // nothing.
  bool step(State& s, double t1, bool afterJump, Eigen::VectorXd& alpha, NewtonCounts& counts,
            TangentPoint& tangent);
  // Assembles and factors the iteration matrix at `tangent` (none if its q is empty).
  void restoreTangent(const TangentPoint& tangent);
  const NewtonFailure& failure() const { return failure_; }

  // The convergence test, on R and on the last correction dx: what the error does to the
  // step's end, max_i |v_i| / scale_i x max(beta' h^2, gamma' h / (max_j |qdot_j| / scale_j +
  // 1 / t_end)) <= tolerance, with scale_i the scene's size L (the largest beam length) for a
  // length (and a sliding coordinate), 1 rad for a rotation: the displacement relative to L
  // and the velocity relative to the velocities. (The displacement alone let the velocity
  // error h R grow as 1 / h: on the slider-crank E_kin at t = 3 went from 147 to 128 as dt
  // fell from 4e-4 to 2.5e-5, RK4 138; accelerations to a relative tolerance failed at stiff
  // omega h, where R's round-off grows as (omega h)^2.)
  const Eigen::VectorXd& scales() const { return scale_; }

 private:
  // Stages of step(): the acceleration at the start, the predictor, the Newton loop.
  void start(const State& s, bool afterJump, Eigen::VectorXd& alpha, NewtonCounts& counts);
  void kinematics(double h);              // x -> a_{n+1}, q, qdot (the drives at t1)
  double residual(NewtonCounts& counts);  // R(x), and its error
  double relativeError(const Eigen::VectorXd& v) const;
  bool iterate(double h, NewtonCounts& counts, TangentPoint& tangent);
  bool needsRefresh(double h, double error, double previous) const;
  bool refresh(double h, NewtonCounts& counts, TangentPoint& tangent);
  bool factorAt(const Eigen::VectorXd& q, double h);
  bool fails(int iterations, double error, const char* reason);

  std::shared_ptr<const Dynamics> owner_;
  const Dynamics& dyn_;
  AlphaCoefficients c_;
  double tolerance_;
  int maxIterations_;
  bool full_;
  Eigen::VectorXd scale_;
  DynamicsWorkspace ws_;
  TangentWorkspace tw_;
  Eigen::MatrixXd S_;  // M + beta' h^2 K at the last refresh
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  double factoredH_ = 0.0;          // h of the factor in lu_ (0: none)
  bool fresh_ = false;              // lu_ was factored at this step's iterate
  std::vector<int> factoredSides_;  // the stops' sides it was assembled with
  // The step: q_n, qdot_n, qdd_n, a_n; the iterate x, its a_{n+1}, its state (t1, q, qdot),
  // A(x), R, M R, the correction.
  Eigen::VectorXd q0_, v0_, acc0_, a0_, x_, a1_, A_, R_, MR_, dx_;
  State trial_;
  double power0_ = 0.0, power1_ = 0.0;
  double correction_ = INFINITY;  // the last correction's error
  double floor_ = 0.0;            // 1 / t_end [1/time]
  double cq_ = 0.0, cv_ = 0.0;    // beta' h^2, gamma' h of the step
  // The acceleration at the start is that of the last step's end (A_, power1_) when s is
  // that state (trial_) and no load jumps there.
  bool cached_ = false;
  NewtonFailure failure_;
};

}  // namespace efgsim
