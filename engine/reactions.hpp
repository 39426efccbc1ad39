#pragma once
// Support reactions, read out at history rows (never in the step). On the full parameters
// the equations of motion hold with the supports' generalized forces R added:
//   M_full dddot + f_int(d) = f_ext(t) + f_g + R,   dddot = J qdd + Jdot qdot,
// so R = M_full dddot + f_int - f_ext - f_g, nonzero only where a support acts. With physical
// parameters (modified EFG, FEM) a fixed parameter's R_i is the point force (or moment) the
// support exerts on the beam, since N_i(x_support) = delta. With plain MLS (penalty, Lagrange)
// nothing is fixed: R = sum_r G_r' lambda_r over the constraint rows (G_r = the row's N_j(x)),
// and the multiplier lambda_r, solved from R by least squares, is the point force of row r
// (-alpha g for a penalty row, the Lagrange multiplier itself for a Lagrange row). A joint's
// dependent rows that depend on a fixed parameter pass their share to it (a translational
// joint's slider point near a supported rail end): R_i = (J' res)_i with parameter i free.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "engine/dynamics.hpp"

namespace efgsim {

struct SupportReaction {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();  // force x, y [force], moment [force length]
  std::array<bool, 3> fixed{false, false, false};   // the components it fixes (others are 0)
};

// One entry per model.supports entry that has a name, in order (none: nothing is evaluated).
// qdd is computed from (t, q, qdot) with the loads' factor from the left at a jump (side -1,
// the value a step ending at t used).
std::vector<SupportReaction> supportReactions(const Dynamics& dyn, const State& s);

}  // namespace efgsim
