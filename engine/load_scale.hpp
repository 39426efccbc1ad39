#pragma once
// How hard a load pulls for the stiffness it acts on: what a failed run names when its step was
// well inside the stability limit, so that the step is not the likely cause (docs/stability.md,
// "When the step is not the cause").
//
// The measure is the end rotation, in linear statics, of the loaded beam as a cantilever
// clamped at the end farther from a point load [rad]: F a^2 / (2 EI) for a point force whose
// component across the beam's axis is F, M a / EI for a point moment M, with a the distance
// from the clamp (the larger of x and L - x), and q L^3 / (6 EI) for a distributed force whose
// component across the axis is q, m L^2 / (2 EI) for a distributed moment m (L the beam's
// length, EI its bending rigidity). Along the axis a load bends nothing, so it does not count.
// Above about 1 the beam is in large deflection, which the model covers; orders of magnitude
// beyond, the motion is faster than any step resolves.
#include <optional>
#include <string>

#include "engine/model.hpp"

namespace efgsim {

struct LoadScale {
  std::string key;   // the load's scene key
  std::string beam;  // the loaded beam's name
  // "transverse force", "moment", "transverse distributed force" or "distributed moment"
  const char* component = "";
  double value = 0.0;     // its magnitude at time t [force, force length, force/length or force]
  double rotation = 0.0;  // the cantilever end rotation above [rad]
};

// The load with the largest cantilever rotation at time t, or nullopt if no load acts then.
std::optional<LoadScale> largestLoad(const Model& model, double t);

}  // namespace efgsim
