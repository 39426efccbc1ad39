#pragma once
// What a dynamic command says about its base step before it runs (stderr): the step that
// solver.dt = "auto" took, or a warning that a fixed RK4 step exceeds the stability limit
// estimated at t = 0 (engine/step_limit.hpp, docs/stability.md); for generalized-alpha, which
// is implicit, a note that dt exceeds that explicit limit (no warning).
#include <string>

#include "engine/simulator.hpp"

namespace efgsim {

// The note or warning for `sim` (built from a model whose solver spec is `spec`); empty if
// there is nothing to say.
std::string stepNote(const Simulator& sim, const SolverSpec& spec);

// Prints stepNote to stderr, if any.
void reportStep(const Simulator& sim, const SolverSpec& spec);

}  // namespace efgsim
