#include "engine/step_limit.hpp"

#include <algorithm>

namespace efgsim {

StepLimit stepLimit(const Dynamics& dyn, const Eigen::VectorXd& q, const SolverSpec& solver) {
  StepLimit l;
  const double lambda = dyn.maxEigenvalue(q);  // end stops excluded (see the header)
  // A state far from equilibrium (a blown-up run) can give no finite estimate: NaN then.
  l.omegaMax = std::isfinite(lambda) ? std::sqrt(std::max(lambda, 0.0)) : NAN;
  if (dyn.model().anyStop() && solver.stopIntegration == SolverSpec::StopIntegration::Impulse) {
    l.bound = kVerletBound;
    l.verlet = true;
  }
  return l;
}

}  // namespace efgsim
