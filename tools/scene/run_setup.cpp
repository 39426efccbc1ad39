#include "tools/scene/run_setup.hpp"

namespace efgsim {

std::unique_ptr<Dynamics> buildDynamics(const Scene& scene, const Model& model) {
  try {
    return std::make_unique<Dynamics>(Dynamics::build(model));
  } catch (const ModelError& e) {
    throw locate(scene, e);
  }
}

std::unique_ptr<Simulator> buildSimulator(const Scene& scene, const Dynamics& dyn) {
  try {
    return std::make_unique<Simulator>(dyn, dyn.model().solver);
  } catch (const ModelError& e) {
    throw locate(scene, e);
  }
}

}  // namespace efgsim
