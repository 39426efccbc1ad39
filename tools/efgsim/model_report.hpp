#pragma once
// `efgsim check`: the model a scene builds. Its unknowns by beam and joint, what a run
// evaluates (Gauss points, loads, the mass matrix and its factor, joints, end stops) and what
// it does not build, and for a dynamic scene the base step against its stability limit; with
// generalized-alpha its coefficients, what each Newton iteration evaluates and solves with, and
// what Newton did over the first 50 steps (run on a simulator of its own from t = 0).
#include <string>

#include "engine/dynamics.hpp"
#include "engine/simulator.hpp"
#include "tools/scene/scene_loader.hpp"

namespace efgsim {

// `dyn` and `sim` (built from `model`) for a dynamic scene, null for a static one.
std::string modelReport(const Scene& scene, const Model& model, const Dynamics* dyn,
                        const Simulator* sim);

}  // namespace efgsim
