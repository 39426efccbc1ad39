#pragma once
// Drives a Runge-Kutta method over time: constant steps dt (the paper's RK4) or an adaptive
// embedded pair, never stepping across a load discontinuity, and checking every step for NaN or
// blow-up. The step allocates nothing.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/dynamics.hpp"
#include "engine/end_stop.hpp"
#include "engine/generalized_alpha.hpp"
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

// Everything of a Simulator that is not derived from the model: with a State, it continues a
// run bit for bit (checkpoints, stepping back). The Simulator keeps its own as one member.
struct SimulatorMemo : ContactLog {  // the contacts so far and each joint's open one
  double h = 0.0;                    // adaptive: the next step proposal [time]
  double tBase = 0.0;  // constant steps count from here: step n ends at tBase + (n - stepBase) dt
  long stepBase = 0;
  long rejected = 0, substeps = 0, rhsEvaluations = 0;
  bool started = false;  // the energy check's reference: set at the first step
  double energy0 = 0.0;  // mechanical energy (with E_gravity) at the start [energy]
  double maxWork = 0.0;  // largest |W_ext| (+ |E_gravity|) since the start, at the checks

  double startWork = 0.0;  // W_ext of the first state advanced [energy]

  // Generalized-alpha (engine/generalized_alpha.hpp): the algorithmic acceleration a_n of the
  // state at alphaT (empty before the first implicit step; a state at another time restarts
  // it with a = qdd), and the Newton counts of the run.
  Eigen::VectorXd alphaAcc;
  double alphaT = 0.0;
  TangentPoint alphaTangent;  // where its iteration matrix in use was assembled
  NewtonCounts newton;
};

// An event of an end stop located inside a constant step (docs/joint-dynamics.md, "Contact
// events"): a contact's engagement (clearance 0, moving in), its deepest point (the slider's
// speed along the rail 0) or its release (clearance 0, moving out). `contact` indexes
// Simulator::contacts().
struct StopEvent {
  enum class Kind { Engage, Peak, Release } kind = Kind::Engage;
  std::size_t contact = 0;
};

class Simulator {
 public:
  // With solver.autoDt the base step is kAutoStepSafety times the stability limit at the
  // dynamics' initial state (engine/step_limit.hpp); ModelError("solver.dt") if it has none.
  // The Simulator shares its Dynamics (which shares its Model): it can never outlive them.
  // std::invalid_argument if `dynamics` is null.
  Simulator(std::shared_ptr<const Dynamics> dynamics, const SolverSpec& solver);
  // Takes the Dynamics over (a Dynamics::build(...) result, or std::move of one).
  Simulator(Dynamics&& dynamics, const SolverSpec& solver);

  // One step: constant-step methods advance to t = (n + 1) dt (split at load breakpoints
  // inside); the adaptive pair takes one accepted step. Never passes t_end. Returns false on
  // failure (failure() says what); the state is then the last good one.
  bool advance(State& s);
  bool finished(const State& s) const { return s.t >= spec_.tEnd; }

  const StepFailure& failure() const { return failure_; }
  long rhsEvaluations() const { return rk_.rhsEvaluations(); }
  long rejectedSteps() const { return memo_.rejected; }
  const ButcherTable& table() const { return rk_.table(); }
  // "rk4", "dopri5" or "generalized-alpha": what integrates the steps.
  std::string integratorName() const;
  // The implicit integrator's Newton counts so far (zero for the explicit ones).
  const NewtonCounts& newtonCounts() const { return memo_.newton; }
  bool implicit() const { return alpha_ != nullptr; }
  // The solver settings in use, with solver.dt = "auto" resolved: the one source of the step.
  const SolverSpec& solver() const { return spec_; }
  // The base step in use [time] (the initial step of the adaptive pair).
  double dt() const { return spec_.dt; }

  // Largest stable base step at state s (StepLimit::limit: 2 sqrt 2 / omega_max for RK4).
  double stableStep(const State& s) const;
  // The stability limit where the run starts: at the first state advanced, or before that at
  // the dynamics' initial state. Computed once, on first use (a power iteration).
  const StepLimit& initialLimit() const;

  const Dynamics& dynamics() const { return dyn_; }
  const std::shared_ptr<const Dynamics>& sharedDynamics() const { return owner_; }

  const std::vector<Contact>& contacts() const { return memo_.contacts; }
  // Joint k's open contact (an index into contacts()), or -1 while its stop is free.
  int openContact(int joint) const { return memo_.open[static_cast<std::size_t>(joint)]; }
  // Called with the state at every located stop event (constant steps only). A visitor that
  // returns true pauses the run there: advance() returns true with s.t inside the step and
  // s.step unchanged, and the next advance() goes on to the same grid point. The steps land on
  // events as on landing times; a visitor of neither changes no result.
  void setEventVisitor(std::function<bool(const StopEvent&, const State&)> visit) {
    onEvent_ = std::move(visit);
  }
  // Copies into / restores from `m` (reusing its storage). restore() checks the sizes.
  void save(SimulatorMemo& m) const;
  void restore(const SimulatorMemo& m);
  // Times the steps land on exactly (split there, as at load jumps), where `visit(k, s)`
  // sees the state at times[k] (a study's output times: no interpolation). A redone step
  // visits again; the last visit counts. Times outside (t, t_end] are never visited.
  void setLandingTimes(std::vector<double> times,
                       std::function<void(std::size_t, const State&)> visit);
  // Constant steps continue from s with the current dt (after a change of solver.dt).
  void rebase(const State& s) { memo_.tBase = s.t, memo_.stepBase = s.step; }
  long substeps() const { return memo_.substeps; }
  // Every this many steps the energy balance is checked: a run that creates more energy
  // than was put in (the initial energy plus the largest |W_ext|) is unstable.
  static constexpr long kEnergyCheckSteps = 8;
  // The impulse option's fallback sub-steps resolve an engaged end stop: omega_stop dt_sub <=
  // this over the whole base step.
  static constexpr double kStopStepFactor = 0.1;
  // The sub-steps of an engaged stop between its located events (engine/stop_events.cpp):
  // omega_stop dt_sub = this [rad], about 21 per engagement. Measured on the joint scene at dt =
  // 1.25e-4: the first five contact times move by at most 7e-8 against 0.1 and 0.025
  // (docs/joint-dynamics.md), far below the base step's error.
  static constexpr double kEngagedStepFactor = 0.15;
  // How far past a rail's end (a fraction of its length) a compressed end stop may carry the
  // slider before the run fails: beyond the end the rail is only continued linearly. The
  // softest stop tested to hold, k = 1e6 in the paper's joint, reaches 8e-5.
  static constexpr double kStopOvershoot = 1e-3;

 private:
  // The stages of advance(), in order.
  void begin(const State& s);   // the energy check's reference, at the first step
  bool constantStep(State& s);  // RK4 to the next multiple of dt; false: paused at an event
  bool adaptiveStep(State& s);  // one accepted Dormand-Prince step
  bool implicitStep(State& s);  // generalized-alpha to the next multiple of dt
  bool newtonFailed(State& s);  // records the Newton failure (false)
  bool implicitPiece(State& s, double end, int depth = 0);
  bool locatePhaseChange(const State& a, State& b, bool jump, double& tau);
  static double hermiteRoot(double g0, double g1, double d0, double d1);
  // At most this many stop phase changes are located inside one implicit piece.
  static constexpr int kMaxImplicitCuts = 16;
  double energyAllowance() const;
  bool checkStep(State& s);  // after the step: finite, on the rails, no energy created
  // Parts of the constant step.
  double stepTarget(const State& s) const;
  // Number of joints whose slider is at or can reach its stop within h, and the last of them.
  int stopsNear(const State& s, double h, int& joint) const;
  void integrateNearStops(State& s, double target);
  int stopPieces(const State& s, double target);
  // RK4 to target in `pieces` equal sub-steps, split at jumps and landing times; returns
  // whether an end stop pushed in any stage.
  bool rk4To(State& s, double target, int pieces);
  // Kick (slow forces, h/2) - exact flow of joint k's stop spring (h) - kick (h/2).
  void impulseStep(State& s, double target, int joint);
  // Half the drives' work over [t0, t1] at the reactions of the last evaluation in ws_:
  // 0.5 sum R (g(t1) - g(t0)), one end's share of the trapezoidal rule.
  double driveWorkEstimate(double t0, double t1) const;
  void trackContacts(const State& before, const State& after);
  // The contact events of the constant step (engine/stop_events.cpp): pieces to `target`,
  // each ending at its earliest event; false if a visitor paused the run at one.
  struct PendingEvent;
  bool eventStep(State& s, double target);
  bool eventAtStart(const State& s, PendingEvent& ev);
  void setHolds();
  double pieceEnd(const State& s, double target) const;
  bool findEvent(const State& a, const State& b, PendingEvent& ev) const;
  static double peakTolerance(const State& a, const State& b, int xi);
  double eventFunction(const PendingEvent& ev, const State& x) const;
  bool locateEvent(const PendingEvent& ev, State& s);
  void accumulateContacts(const State& a, const State& b);
  bool applyEvent(const PendingEvent& ev, const State& s);
  // The part of a State that a step changes and a failed or redone step restores.
  static void copy(const State& from, State& to);
  // What a failure's message advises: nothing, a constant step (the step size is the likely
  // cause: the stability limit and a suggested dt), or the adaptive pair's tolerances.
  enum class Hint { None, StepSize, Tolerances };
  // Restores the last good state and records the failure with the advice `hint`.
  bool fail(State& s, const std::string& why, Hint hint = Hint::StepSize);
  std::string stepAdvice() const;
  bool stepWellInsideLimit(const State& s) const;
  std::string loadsAdvice(const State& s) const;
  std::string toleranceAdvice() const;
  // A message if a slider has left its rail, else "".
  std::string offRail(const State& s) const;
  bool finite(const State& s) const;
  double nextBreakpoint(double t) const;
  void visitLandings(const State& s);

  std::shared_ptr<const Dynamics> owner_;  // keeps dyn_ alive
  const Dynamics& dyn_;                    // *owner_: the step reads it through one load
  SolverSpec spec_;                        // dt resolved
  RungeKutta rk_;
  std::unique_ptr<GeneralizedAlpha> alpha_;  // solver.integrator = "generalized_alpha"
  Eigen::VectorXd alphaSave_;                // a_n at an implicit step's start (redone steps)
  double allowance_ = 1.0;                   // energyAllowance() of the run
  SimulatorMemo memo_;
  double blowUp_;       // displacement bound beyond which the run has blown up [length]
  bool stops_ = false;  // some joint has an end stop: only then is any stop evaluated
  State start_;         // the first state advanced (preallocated)
  mutable StepLimit limit0_;
  mutable bool haveLimit0_ = false;
  State last_;                   // last good state (preallocated)
  State prev_;                   // state before the latest sub-step (preallocated)
  State ev0_, trial_;            // a piece's start, a trial integration of it (preallocated)
  std::vector<StopHold> holds_;  // per joint: the phase its stop is held in (stop_events.cpp)
  DynamicsWorkspace ws_;         // for stop-frequency queries during a step
  std::vector<double> landing_;  // sorted landing times
  std::size_t nextLanding_ = 0;
  std::function<void(std::size_t, const State&)> visit_;
  std::function<bool(const StopEvent&, const State&)> onEvent_;
  Eigen::VectorXd a_, z_, d0_, d1_, f0_, f1_;  // impulse-step buffers
  StepFailure failure_;
};

}  // namespace efgsim
