#pragma once
// Drives a Runge-Kutta method over time: constant steps dt (the paper's RK4) or an adaptive
// embedded pair, never stepping across a load discontinuity, and checking every step for NaN or
// blow-up. The step allocates nothing.
#include <string>

#include "engine/dynamics.hpp"
#include "engine/runge_kutta.hpp"

namespace efgsim {

struct StepFailure {
  double t = 0.0;            // time of the last good state
  long step = 0;             // steps completed before the failure
  double suggestedDt = 0.0;  // from the RK4 stability limit at the last good state
  std::string message;
};

class Simulator {
public:
  Simulator(const Dynamics& dynamics, const SolverSpec& solver);

  // One step: constant-step methods advance to t = (n + 1) dt (split at load breakpoints
  // inside); the adaptive pair takes one accepted step. Never passes t_end. Returns false on
  // failure (failure() says what); the state is then the last good one.
  bool advance(State& s);
  bool finished(const State& s) const { return s.t >= tEnd_; }

  const StepFailure& failure() const { return failure_; }
  long rhsEvaluations() const { return rk_.rhsEvaluations(); }
  long rejectedSteps() const { return rejected_; }
  const ButcherTable& table() const { return rk_.table(); }

  // Largest stable RK4 step at state s: 2.785 / omega_max (the real-axis limit, the smaller).
  double stableStep(const State& s) const;

private:
  bool finite(const State& s) const;
  bool fail(State& s, const std::string& why);
  double nextBreakpoint(double t) const;

  const Dynamics& dyn_;
  SolverSpec spec_;
  RungeKutta rk_;
  double tEnd_;
  double h_;              // adaptive: current step proposal
  double blowUp_;         // displacement bound beyond which the run has blown up [length]
  long rejected_ = 0;
  State last_;            // last good state (preallocated)
  StepFailure failure_;
};

}  // namespace efgsim
