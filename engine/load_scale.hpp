#pragma once
// How hard a load pulls for the stiffness it acts on: what a failed run names when its step was
// well inside the stability limit, so that the step is not the likely cause (docs/stability.md,
// "When a run fails").
//
// The measure is the end rotation of a cantilever of the loaded beam under the load in linear
// statics [rad]: F L^2 / (2 EI) for a point force F, M L / EI for a point moment M,
// q L^3 / (6 EI) for a distributed force q and m L^2 / (2 EI) for a distributed moment m
// (L the beam's length, EI its bending rigidity). Above about 1 the beam is in large deflection,
// which the model covers; orders of magnitude beyond, the motion is faster than any step
// resolves.
#include <optional>
#include <string>

#include "engine/model.hpp"

namespace efgsim {

struct LoadScale {
  std::string key;             // the load's scene key
  std::string beam;            // the loaded beam's name
  const char* component = "";  // "force", "moment", "distributed force", "distributed moment"
  double value = 0.0;          // magnitude at time t [force, force length, force/length or force]
  double rotation = 0.0;       // the cantilever end rotation above [rad]
};

// The load with the largest cantilever rotation at time t, or nullopt if no load acts then.
std::optional<LoadScale> largestLoad(const Model& model, double t);

}  // namespace efgsim
