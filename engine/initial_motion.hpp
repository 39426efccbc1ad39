#pragma once
// [initial]: a rigid motion of the whole scene at t = 0, v(X) = v0 + omega e_z x (X - a), in the
// generalized coordinates. The field is linear along every (straight) beam, and every shape
// provider here reproduces linear fields exactly (MLS with a linear basis, Eq. 45; the modified
// N*, whose parameters are the physical values at their points; FEM), so the parameters are the
// field's values at the nodes (at the physical point, for a modified node): udot = v0x -
// omega (Y - a_y), vdot = v0y + omega (X - a_x), psidot = omega. The motion must be one the
// constraints allow: a fixed parameter must get 0, the members of a pinned class (or a skew
// roller's u and v, d_i = w_i q_k) one value of q_k; a translational joint's slider moves with
// its rail, so xidot = 0. Anything else is refused with the residual, never projected away.
#include "engine/model.hpp"

namespace efgsim {

// qdot at t = 0 (q = 0: undeformed). Throws ModelError at `initial.velocity` (or
// `initial.angular_velocity`) naming the beam, point and component a constraint stops, and the
// velocity the field gives it there.
Eigen::VectorXd initialVelocity(const Model& m);

}  // namespace efgsim
