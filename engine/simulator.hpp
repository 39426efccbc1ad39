#pragma once
// Drives a Runge-Kutta method over time: constant steps dt (the paper's RK4) or an adaptive
// embedded pair, never stepping across a load discontinuity, and checking every step for NaN or
// blow-up. The step allocates nothing.
#include <functional>
#include <string>
#include <vector>

#include "engine/dynamics.hpp"
#include "engine/runge_kutta.hpp"
#include "engine/step_limit.hpp"

namespace efgsim {

struct StepFailure {
  double t = 0.0;            // time of the last good state
  long step = 0;             // steps completed before the failure
  double suggestedDt = 0.0;  // from the stability limit at t = 0; NaN if the failure is not
                             // one of the step (a slider that left its rail)
  std::string message;
};

// One engagement of an end stop.
struct Contact {
  int joint = 0;
  int side = 0;           // +1 the rail's end, -1 its start
  double tStart = 0.0;    // when the slider entered the gap (interpolated within the step)
  double tEnd = -1.0;     // when it left; < 0 while still engaged
  double peakForce = 0.0; // largest |stop force| [force]
};

// Everything of a Simulator that is not derived from the model: with a State, it continues a
// run bit for bit (checkpoints, stepping back).
struct SimulatorMemo {
  double h = 0.0;          // adaptive: the next step proposal [time]
  double tBase = 0.0;      // constant steps count from here: step n ends at tBase + (n - stepBase) dt
  long stepBase = 0;
  long rejected = 0, substeps = 0, rhsEvaluations = 0;
  bool started = false;    // the energy check's reference: set at the first step
  double energy0 = 0.0, maxWork = 0.0, startWork = 0.0;
  std::vector<Contact> contacts;
  std::vector<int> open;   // per joint: index of its open contact, or -1
};

class Simulator {
public:
  // With solver.autoDt the base step is kAutoStepSafety times the stability limit at the
  // dynamics' initial state (engine/step_limit.hpp); ModelError("solver.dt") if it has none.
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
  // The base step in use [time] (the initial step of the adaptive pair).
  double dt() const { return spec_.dt; }

  // Largest stable base step at state s (StepLimit::limit: 2 sqrt 2 / omega_max for RK4).
  double stableStep(const State& s) const;
  // The stability limit where the run starts: at the first state advanced, or before that at
  // the dynamics' initial state. Computed once, on first use (a power iteration).
  const StepLimit& initialLimit() const;

  const std::vector<Contact>& contacts() const { return contacts_; }
  // Copies into / restores from `m` (reusing its storage). restore() checks the sizes.
  void save(SimulatorMemo& m) const;
  void restore(const SimulatorMemo& m);
  // Times the steps land on exactly (split there, as at load jumps), where `visit(k, s)`
  // sees the state at times[k] (a study's output times: no interpolation). A redone step
  // visits again; the last visit counts. Times outside (t, t_end] are never visited.
  void setLandingTimes(std::vector<double> times, std::function<void(std::size_t, const State&)> visit);
  // Constant steps continue from s with the current dt (after a change of solver.dt).
  void rebase(const State& s) { tBase_ = s.t, stepBase_ = s.step; }
  long substeps() const { return substeps_; }
  // Every this many steps the energy balance is checked: a run that creates more energy
  // than was put in (the initial energy plus the largest |W_ext|) is unstable.
  static constexpr long kEnergyCheckSteps = 8;
  // Sub-steps resolve an engaged end stop: omega_stop * dt_sub <= this.
  static constexpr double kStopStepFactor = 0.1;

private:
  bool finite(const State& s) const;
  void rk4To(State& s, double target, int pieces);  // `pieces` equal sub-steps, split at jumps
  // Kick (slow forces, h/2) - exact flow of joint k's stop spring (h) - kick (h/2).
  bool impulseStep(State& s, double target, int joint);
  // Exact motion of xi under the stop spring alone for time h from (xi, u); records contacts
  // if `record`. Returns whether the stop is engaged at any time in the step.
  bool stopFlow(int joint, double t0, double h, double omega, double& xi, double& u, bool record);
  bool stopsNear(const State& s, double h) const;
  void trackContacts(const State& before, const State& after);
  // Restores the last good state and records the failure; `stepHint`: the step size is the
  // likely cause, so the message names the stability limit and suggests a step.
  bool fail(State& s, const std::string& why, bool stepHint = true);
  // Index of a joint without an end stop whose slider has left its rail, or -1.
  int offRail(const State& s) const;
  double nextBreakpoint(double t) const;

  const Dynamics& dyn_;
  SolverSpec spec_;
  RungeKutta rk_;
  double tEnd_;
  double h_;              // adaptive: current step proposal
  double tBase_ = 0.0;    // constant steps: step n ends at tBase_ + (n + 1 - stepBase_) dt
  long stepBase_ = 0;
  double blowUp_;         // displacement bound beyond which the run has blown up [length]
  bool stops_ = false;    // some joint has an end stop: only then is any stop evaluated
  double energy0_ = 0.0;  // mechanical energy at the start
  double maxWork_ = 0.0;  // largest |W_ext| since the start, at the energy checks
  bool started_ = false;
  State start_;           // the first state advanced (preallocated)
  mutable StepLimit limit0_;
  mutable bool haveLimit0_ = false;
  long rejected_ = 0;
  long substeps_ = 0;
  State last_;            // last good state (preallocated)
  State prev_;            // state before the latest sub-step (preallocated)
  DynamicsWorkspace ws_;  // for stop-frequency queries during a step
  void visitLandings(const State& s);
  std::vector<Contact> contacts_;
  std::vector<int> open_;
  std::vector<double> landing_;  // sorted landing times
  std::size_t nextLanding_ = 0;
  std::function<void(std::size_t, const State&)> visit_;
  Eigen::VectorXd a_, z_, d0_, d1_, f0_, f1_;  // impulse-step buffers
  StepFailure failure_;
};

}  // namespace efgsim
