#include "tools/scene/run_setup.hpp"

namespace efgsim {

std::shared_ptr<const Dynamics> buildDynamics(const Scene& scene, Model model) {
  try {
    return std::make_shared<const Dynamics>(Dynamics::build(std::move(model)));
  } catch (const ModelError& e) {
    throw locate(scene, e);
  }
}

std::unique_ptr<Simulator> buildSimulator(const Scene& scene, std::shared_ptr<const Dynamics> dyn) {
  try {
    const SolverSpec& solver = dyn->model().solver;
    return std::make_unique<Simulator>(std::move(dyn), solver);
  } catch (const ModelError& e) {
    throw locate(scene, e);
  }
}

const char* locatesNoEvents(SolverSpec::Integrator integrator) {
  switch (integrator) {
    case SolverSpec::Integrator::DormandPrince54:
      return "the adaptive pair (solver.integrator = \"dopri5\")";
    case SolverSpec::Integrator::GeneralizedAlpha:
      return "generalized-alpha (solver.integrator = \"generalized_alpha\")";
    case SolverSpec::Integrator::Rk4:
      break;
  }
  return "RK4";
}

}  // namespace efgsim
