#pragma once
// The dynamics and the simulator of a scene, built the one way every command builds them:
// their ModelErrors (a massless beam, no stability limit for dt = "auto") located in the scene.
#include <memory>

#include "engine/dynamics.hpp"
#include "engine/simulator.hpp"
#include "tools/scene/scene_loader.hpp"

namespace efgsim {

// Throws SceneError.
std::unique_ptr<Dynamics> buildDynamics(const Scene& scene, const Model& model);
std::unique_ptr<Simulator> buildSimulator(const Scene& scene, const Dynamics& dyn);

}  // namespace efgsim
