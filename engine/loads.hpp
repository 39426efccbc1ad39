#pragma once
// External dead loads (global frame) as a vector on the full parameters.
#include <Eigen/Core>

#include "engine/model.hpp"

namespace efgsim {

// Point loads: f_{3i+c} += N_i(x_p) F_c; distributed: f_{3i+c} += integral of N_i q_c dx.
// One load with its factor 1 (its time history is not applied).
Eigen::VectorXd loadVector(const Model& model, const LoadSpec& load);
// All loads with factor 1 (statics). Work of the loads on a displacement d is f . d (W_ext).
Eigen::VectorXd externalLoad(const Model& model);

}  // namespace efgsim
