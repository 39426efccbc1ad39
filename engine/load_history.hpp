#pragma once
// Time histories that scale a load: constant, rectangular pulse, piecewise-linear table.
#include <vector>

namespace efgsim {

struct LoadHistory {
  enum class Kind { Constant, Pulse, Table } kind = Kind::Constant;
  double start = 0.0, end = 0.0;  // pulse: factor 1 on [start, end], 0 elsewhere [time]
  std::vector<double> t, f;       // table: times (increasing) and factors; constant beyond

  // The factor at time t. `side` resolves a jump at exactly t: +1 the limit from the right
  // (a step starting at t), -1 from the left (a step ending at t), 0 either.
  double factor(double time, int side = 0) const;
  // Times where the factor jumps or kinks; a fixed-step integrator splits steps there.
  std::vector<double> breakpoints() const;
};

}  // namespace efgsim
