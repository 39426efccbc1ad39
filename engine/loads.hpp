#pragma once
// External dead loads (global frame) as a vector on the full parameters.
#include <Eigen/Core>

#include "engine/model.hpp"

namespace efgsim {

// Point loads: f_{3i+c} += N_i(x_p) F_c; distributed: f_{3i+c} += integral of N_i q_c dx.
// One load with its factor 1 (its time history is not applied).
Eigen::VectorXd loadVector(const Model& model, const LoadSpec& load);
// All loads with factor 1, and the weight if the scene has gravity (statics). Work of the loads on
// a displacement d is f . d (W_ext).
Eigen::VectorXd externalLoad(const Model& model);
// The weight of the beams (rhoA) and point masses under model.gravity, constant in time. A
// potential, not a load doing work W_ext: E_gravity = -f_g . d (zero in the reference).
Eigen::VectorXd gravityLoad(const Model& model);

}  // namespace efgsim
