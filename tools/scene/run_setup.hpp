#pragma once
// The dynamics and the simulator of a scene, built the one way every command builds them:
// their ModelErrors (a massless beam, no stability limit for dt = "auto") located in the scene.
#include <memory>

#include "engine/dynamics.hpp"
#include "engine/simulator.hpp"
#include "tools/scene/scene_loader.hpp"

namespace efgsim {

// Throws SceneError. The Simulator shares the Dynamics, the Dynamics its Model: each lives as
// long as whatever holds it.
std::shared_ptr<const Dynamics> buildDynamics(const Scene& scene, Model model);
std::unique_ptr<Simulator> buildSimulator(const Scene& scene, std::shared_ptr<const Dynamics> dyn);

// The integrators that locate no stop events inside their steps, named for a message: "the
// adaptive pair (solver.integrator = \"dopri5\")", "generalized-alpha (solver.integrator =
// \"generalized_alpha\")"; "RK4" for RK4 (which does).
const char* locatesNoEvents(SolverSpec::Integrator integrator);

}  // namespace efgsim
