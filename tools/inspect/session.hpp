#pragma once
// `efgsim inspect`: one simulation held open for stepping, looking, changing and going back.
// The session owns the scene text and its overrides, the Model built from them (rebuilt by
// `set`), the Dynamics and Simulator on it, the current State and a ring of recent states.
#include <csignal>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/dynamics.hpp"
#include "engine/simulator.hpp"
#include "tools/inspect/checkpoint.hpp"
#include "tools/common/overlay_data.hpp"
#include "tools/scene/scene_loader.hpp"

namespace efgsim {

// A command that cannot be carried out (bad argument, nothing to go back to, ...). The session
// is unchanged.
struct CommandError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// How a run of steps ended.
struct RunResult {
  long steps = 0;
  double wall = 0.0;         // [s]
  bool failed = false;       // the solver failed; the state is the last good one
  bool interrupted = false;  // Ctrl-C
  bool finished = false;     // reached t_end
  bool atEvent = false;      // paused inside a step at a stop event (until contact, ...)
  std::string message;       // the failure, or the contact reached
};

class InspectSession {
 public:
  // Loads and builds the scene; throws SceneError. `interrupt` is polled between steps.
  InspectSession(const std::string& sceneFile, std::vector<std::string> sets,
                 const volatile std::sig_atomic_t* interrupt);
  ~InspectSession();

  // Runs at most n steps.
  RunResult step(long n);
  // Runs until t >= target (the first step at or after it).
  RunResult until(double target);
  // Runs to the next stop event (Simulator::setEventVisitor): until contact, to the start of a
  // new engagement; until peak, to a contact's deepest point; until release, to the end of the
  // open contact or of the next one. With RK4 the state is the one at the event's instant
  // (inside a step: s.step is the last completed step); with the adaptive pair or
  // generalized-alpha, which locate no events, the end of the step in which it happened.
  // CommandError if no joint has an end stop (and for until peak with those two).
  RunResult untilContact();
  RunResult untilPeak();
  RunResult untilRelease();
  // Returns to the state `n` steps back (CommandError if fewer are kept); returns the count.
  long back(long n);
  // `set PATH VALUE`: rebuilds the model; keeps the state where the discretization is the
  // same, else restarts at t = 0. Returns what was done, for the user. Throws SceneError.
  std::string set(const std::string& path, const std::string& value);
  void save(const std::string& file) const;   // OutputError
  std::string load(const std::string& file);  // CheckpointError, SceneError
  void reset();
  // Called after every step of a run (a progress display); may be empty.
  void onStep(std::function<void(const State&)> f) { onStep_ = std::move(f); }

  const Scene& scene() const { return *scene_; }
  const Model& model() const { return dyn_->model(); }
  const Dynamics& dynamics() const { return *dyn_; }
  const Simulator& simulator() const { return *sim_; }
  const State& state() const { return s_; }
  const OverlayTrack& track() const { return track_; }
  const std::vector<std::string>& sets() const { return sets_; }
  long historySize() const { return count_; }
  long historyCapacity() const { return static_cast<long>(ring_.size()); }
  // The time of the state n steps back (1 <= n <= historySize()); the current t for n = 0.
  double historyTime(long n) const;

 private:
  // A scene with its model, dynamics and simulator, built together before they replace the
  // session's (so that a failed build changes nothing).
  struct Built {
    std::unique_ptr<Scene> scene;
    std::shared_ptr<const Dynamics> dyn;  // owns its Model
    std::unique_ptr<Simulator> sim;
  };
  struct Entry {
    State s;
    SimulatorMemo memo;
    double scale = 0.0;
    // What the memo was saved under: the step grid and step proposal depend on dt and the
    // integrator, the energy reference on the model (generation_ counts the `set`s kept).
    double dt = 0.0;
    SolverSpec::Integrator integrator = SolverSpec::Integrator::Rk4;
    long generation = 0;
  };
  template <class Stop>
  RunResult run(long maxSteps, Stop stop);
  RunResult untilEvent(StopEvent::Kind kind, const char* command);
  std::string eventText(StopEvent::Kind kind, std::size_t contact, bool located) const;
  Built build(const std::vector<std::string>& sets, const std::string& text,
              const std::string& file) const;
  void adopt(Built b);
  void clearHistory();
  void push();
  // Makes a memo saved under another dt, integrator or model consistent with the current
  // simulator at the state s_ (see session.cpp).
  void conform(SimulatorMemo& m, double wasDt, SolverSpec::Integrator was) const;
  Checkpoint checkpoint() const;

  std::string file_, text_;
  std::vector<std::string> sets_;
  const volatile std::sig_atomic_t* interrupt_;
  std::function<void(const State&)> onStep_;
  std::unique_ptr<Scene> scene_;
  std::shared_ptr<const Dynamics> dyn_;  // owns its Model, shared with sim_
  std::unique_ptr<Simulator> sim_;
  State s_;
  OverlayTrack track_{4000};
  std::vector<Entry> ring_;  // recent states before each step, oldest overwritten
  long head_ = 0, count_ = 0;
  long generation_ = 0;  // `set`s that kept the state: the model of ring entries before one differs
};

}  // namespace efgsim
