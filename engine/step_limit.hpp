#pragma once
// The stability limit of the constant base step, and the automatic step (solver.dt = "auto").
//
// An undamped linear system M qdd + K q = 0 has the first-order eigenvalues +-i omega. Classical
// RK4 multiplies a mode by R(i omega dt), R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, and
// |R(iy)|^2 = 1 - y^6/72 + y^8/576 <= 1 exactly for |y| <= 2 sqrt 2. The base step is stable
// for omega_max dt <= 2 sqrt 2, omega_max^2 the largest eigenvalue of M(q)^-1 J' K(q) J (the
// tangent of the beams, Eq. 39, and of penalty constraints; paper Eq. 44 linearised).
//
// End-stop springs are not part of it: the simulator never integrates an engaged stop with the
// base step. It takes RK4 sub-steps with omega_stop dt_sub <= 0.1, their number sized at every
// engaged base step from the stop's frequency there, or the impulse split (exact stop flow).
// The impulse split's kicks are a Stormer-Verlet step of the slow forces, stable only for
// omega dt < 2: with that option and an end stop the bound is 2 (docs/stability.md).
#include <Eigen/Core>
#include <cmath>

#include "engine/dynamics.hpp"

namespace efgsim {

inline constexpr double kRk4Bound = 2.8284271247461903;  // 2 sqrt 2, RK4 on the imaginary axis
inline constexpr double kVerletBound = 2.0;              // Stormer-Verlet
// solver.dt = "auto" takes this fraction of the limit at t = 0. It covers the rise of
// omega_max along a run (measured up to 14 % in the translational joint) and the impulse
// split's measured limit (0.77 of the Verlet bound there); docs/stability.md.
inline constexpr double kAutoStepSafety = 0.7;

struct StepLimit {
  double omegaMax = 0.0;     // highest angular frequency of the base step's system [rad/time]
  double bound = kRk4Bound;  // the integrator's bound on omega dt
  bool verlet = false;       // the bound is the impulse split's (Stormer-Verlet kicks)
  // Largest stable base step bound / omega_max [time]; infinite without stiffness, NaN if the
  // state gave no finite estimate.
  double limit() const { return omegaMax > 0.0 ? bound / omegaMax : INFINITY; }
  double autoStep() const { return kAutoStepSafety * limit(); }
};

// The limit at configuration q for the integrator that `solver` selects. Allocates (a power
// iteration on the tangent); not for the step.
StepLimit stepLimit(const Dynamics& dyn, const Eigen::VectorXd& q, const SolverSpec& solver);

}  // namespace efgsim
