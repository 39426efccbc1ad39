#include "tools/inspect/session.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <fmt/format.h>
#include <optional>

#include "engine/number_text.hpp"
#include "tools/scene/run_setup.hpp"

namespace efgsim {
namespace {

// The first difference between two specs that changes what the generalized coordinates mean
// (geometry, discretization, supports, joints), or "" if a state of one is a state of the other.
std::string layoutChange(const ModelSpec& a, const ModelSpec& b) {
  if (a.beams.size() != b.beams.size()) return "the number of beams";
  for (std::size_t i = 0; i < a.beams.size(); ++i) {
    const BeamSpec &x = a.beams[i], &y = b.beams[i];
    const std::string beam = "beam '" + y.name + "'";
    if (x.start != y.start || x.end != y.end) return beam + ": its geometry";
    if (x.disc.method != y.disc.method) return beam + ": its discretization method";
    if (x.disc.nodes != y.disc.nodes) return beam + ": its nodes";
    if (x.disc.support != y.disc.support) return beam + ": its support radius";
    if (x.disc.boundary != y.disc.boundary) return beam + ": its boundary-condition method";
  }
  if (a.supports.size() != b.supports.size()) return "the supports";
  for (std::size_t i = 0; i < a.supports.size(); ++i) {
    const SupportSpec &x = a.supports[i], &y = b.supports[i];
    if (x.beam != y.beam || x.at != y.at || x.fix != y.fix) return "support " + y.key;
  }
  if (a.joints.size() != b.joints.size()) return "the joints";
  for (std::size_t i = 0; i < a.joints.size(); ++i) {
    const JointSpec &x = a.joints[i], &y = b.joints[i];
    if (x.slider != y.slider || x.rail != y.rail || x.sliderAt != y.sliderAt)
      return "joint '" + y.name + "': its beams or slider point";
  }
  return "";
}

}  // namespace

InspectSession::InspectSession(const std::string& sceneFile, std::vector<std::string> sets,
                               const volatile std::sig_atomic_t* interrupt)
    : file_(sceneFile),
      text_(readSceneText(sceneFile)),
      sets_(std::move(sets)),
      interrupt_(interrupt) {
  adopt(build(sets_, text_, file_));
  s_ = dyn_->initialState();
  track_.sample(*dyn_, s_, true);
}

InspectSession::~InspectSession() = default;

InspectSession::Built InspectSession::build(const std::vector<std::string>& sets,
                                            const std::string& text,
                                            const std::string& file) const {
  Built b;
  b.scene = std::make_unique<Scene>(parseScene(text, file, sets));
  Model model = buildModel(*b.scene);
  if (model.solver.kind != SolverKind::Dynamic)
    throw SceneError(b.scene->ctx.locate("solver.kind", nullptr), "solver.kind",
                     "inspect needs a dynamic scene (solver.kind = \"dynamic\")");
  b.dyn = buildDynamics(*b.scene, std::move(model));
  b.sim = buildSimulator(*b.scene, b.dyn);
  return b;
}

void InspectSession::adopt(Built b) {
  dyn_ = std::move(b.dyn);
  sim_ = std::move(b.sim);
  scene_ = std::move(b.scene);
  // The ring keeps at most 10000 recent states and at most about 256 MiB of them (a state is
  // q and qdot, 16 bytes per coordinate), but always a few.
  const double bytes = 16.0 * static_cast<double>(dyn_->size()) +
                       64.0 * static_cast<double>(model().joints.size()) + 256.0;
  const auto capacity =
      static_cast<std::size_t>(std::clamp(256.0 * (1 << 20) / bytes, 4.0, 10000.0));
  if (ring_.size() != capacity || (!ring_.empty() && ring_[0].s.q.size() != dyn_->size())) {
    ring_.assign(capacity, Entry{});
    count_ = head_ = 0;
  }
}

void InspectSession::clearHistory() {
  count_ = head_ = 0;
}

void InspectSession::push() {
  Entry& e = ring_[static_cast<std::size_t>(head_)];
  e.s = s_;
  sim_->save(e.memo);
  e.scale = track_.scale();
  e.dt = sim_->dt();
  e.integrator = model().solver.integrator;
  e.generation = generation_;
  head_ = (head_ + 1) % static_cast<long>(ring_.size());
  count_ = std::min(count_ + 1, static_cast<long>(ring_.size()));
}

double InspectSession::historyTime(long n) const {
  if (n <= 0 || n > count_) return s_.t;
  const long cap = static_cast<long>(ring_.size());
  return ring_[static_cast<std::size_t>(((head_ - n) % cap + cap) % cap)].s.t;
}

template <class Stop>
RunResult InspectSession::run(long maxSteps, Stop stop) {
  RunResult r;
  const auto t0 = std::chrono::steady_clock::now();
  while (r.steps < maxSteps) {
    if (sim_->finished(s_)) {
      r.finished = true;
      break;
    }
    if (interrupt_ && *interrupt_) {
      r.interrupted = true;
      break;
    }
    push();
    if (!sim_->advance(s_)) {
      // The simulator is back at the last good state, the one just pushed.
      head_ = (head_ - 1 + static_cast<long>(ring_.size())) % static_cast<long>(ring_.size());
      --count_;
      sim_->restore(ring_[static_cast<std::size_t>(head_)].memo);
      r.failed = true;
      r.message = sim_->failure().message;
      break;
    }
    ++r.steps;
    track_.sample(*dyn_, s_);
    if (onStep_) onStep_(s_);
    if (stop(r)) break;
  }
  if (sim_->finished(s_)) r.finished = true;
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

RunResult InspectSession::step(long n) {
  if (n < 1) throw CommandError("step: N must be at least 1");
  return run(n, [](const RunResult&) { return false; });
}

RunResult InspectSession::until(double target) {
  const double eps = 1e-9 * sim_->dt();
  return run(LONG_MAX, [&](const RunResult&) { return s_.t >= target - eps; });
}

RunResult InspectSession::untilContact() {
  return untilEvent(StopEvent::Kind::Engage, "until contact");
}

RunResult InspectSession::untilPeak() {
  return untilEvent(StopEvent::Kind::Peak, "until peak");
}

RunResult InspectSession::untilRelease() {
  return untilEvent(StopEvent::Kind::Release, "until release");
}

namespace {

// The first contact whose record shows an event of `kind` that `before` (the records when the
// command began) does not: a new one (Engage), a new deepest point (Peak) or an end (Release).
// From `first` on, the first contact open in `before` (the earlier ones are over).
std::optional<std::size_t> newEvent(StopEvent::Kind kind, const std::vector<Contact>& before,
                                    const std::vector<Contact>& now, std::size_t first) {
  if (kind == StopEvent::Kind::Engage)
    return now.size() > before.size() ? std::optional(before.size()) : std::nullopt;
  for (std::size_t i = first; i < now.size(); ++i) {
    const bool seen = i < before.size();
    if (kind == StopEvent::Kind::Release && now[i].tEnd >= 0.0 && (!seen || before[i].tEnd < 0.0))
      return i;
    if (kind == StopEvent::Kind::Peak && now[i].tPeak >= 0.0 &&
        (!seen || now[i].tPeak != before[i].tPeak))
      return i;
  }
  return std::nullopt;
}

}  // namespace

// Runs until the simulator reports an event of `kind` (the visitor pauses the step there), or,
// where no event is located (the adaptive pair, generalized-alpha), until a step's contact
// records show one.
RunResult InspectSession::untilEvent(StopEvent::Kind kind, const char* command) {
  bool stops = false;
  for (const Joint& j : model().joints) stops = stops || j.stop;
  if (!stops)
    throw CommandError(fmt::format("{}: no joint of this scene has an end stop", command));
  const bool located = model().solver.integrator == SolverSpec::Integrator::Rk4;
  if (!located && kind == StopEvent::Kind::Peak)
    throw CommandError(fmt::format(
        "until peak: {} locates no deepest points inside its steps; set solver.integrator "
        "\"rk4\" to stop at them",
        locatesNoEvents(model().solver.integrator)));
  const std::vector<Contact> before = sim_->contacts();
  std::size_t first = before.size();
  for (std::size_t i = 0; i < before.size(); ++i)
    if (before[i].tEnd < 0.0) first = std::min(first, i);
  const double t0 = s_.t;
  std::optional<std::size_t> hit;
  // An event at the current instant (the state paused there) is the one already reached.
  auto visit = [&](const StopEvent& e, const State& at) {
    if (e.kind != kind || at.t <= t0) return false;
    if (kind == StopEvent::Kind::Engage && e.contact < before.size()) return false;
    hit = e.contact;
    return true;
  };
  if (located) sim_->setEventVisitor(visit);
  struct Unset {  // the visitor refers to this frame: never left set
    Simulator& sim;
    ~Unset() { sim.setEventVisitor({}); }
  } unset{*sim_};
  return run(LONG_MAX, [&](RunResult& r) {
    bool atEvent = hit.has_value();
    if (!hit) hit = newEvent(kind, before, sim_->contacts(), first);
    if (!hit) return false;
    r.message = eventText(kind, *hit, atEvent);
    r.atEvent = atEvent;
    return true;
  });
}

// What the state reached: the contact (numbered from 1), its joint, the rail's end and the
// instant, with the figures of the event; `atEvent`: the state is at that instant, else at the
// end of the step in which it happened.
std::string InspectSession::eventText(StopEvent::Kind kind, std::size_t contact,
                                      bool atEvent) const {
  const Contact& c = sim_->contacts()[contact];
  const std::string who = fmt::format("contact {}: joint '{}'", contact + 1,
                                      model().joints[static_cast<std::size_t>(c.joint)].name);
  const char* end = c.side > 0 ? "end" : "start";
  std::string text;
  if (kind == StopEvent::Kind::Engage)
    text = fmt::format("{} engaged at the rail's {} at t = {:.9f}", who, end, c.tStart);
  else if (kind == StopEvent::Kind::Peak && atEvent)  // a local deepest point: the state's
    text = fmt::format(
        "{} deepest in the rail's {} stop at t = {:.9f}: stop force {:.6g} "
        "(the contact's peak so far {:.6g}, penetration {:.6g})",
        who, end, s_.t, std::abs(dyn_->stopForce(c.joint, s_.q)), c.peakForce, c.peakPenetration);
  else if (kind == StopEvent::Kind::Peak)
    text = fmt::format(
        "{} deepest in the rail's {} stop at t = {:.9f}: peak force {:.6g}, "
        "penetration {:.6g}",
        who, end, c.tPeak, c.peakForce, c.peakPenetration);
  else
    text = fmt::format(
        "{} released the rail's {} at t = {:.9f} after {:.6g} (peak force {:.6g}, "
        "impulse {:.6g})",
        who, end, c.tEnd, c.tEnd - c.tStart, c.peakForce, c.impulse);
  if (!atEvent)
    text += fmt::format(" (inside the step; the state is at its end, t = {:.9f})", s_.t);
  return text;
}

long InspectSession::back(long n) {
  if (n < 1) throw CommandError("back: N must be at least 1");
  if (n > count_)
    throw CommandError(count_ == 0 ? std::string("back: no earlier state is kept")
                                   : fmt::format("back: only {} earlier states are kept", count_));
  const long cap = static_cast<long>(ring_.size());
  head_ = ((head_ - n) % cap + cap) % cap;
  count_ -= n;
  const Entry& e = ring_[static_cast<std::size_t>(head_)];
  s_ = e.s;
  // A state from before a `set` has the memo of the model then: brought to the current one as
  // `set` did when it was made (the step after back is the step the current dt gives).
  SimulatorMemo memo = e.memo;
  if (e.generation != generation_) conform(memo, e.dt, e.integrator);
  sim_->restore(memo);
  track_.truncate(s_.step, e.scale);
  return n;
}

// The memo's parts that depend on the solver and the model, made consistent with the current
// simulator at s_: constant steps continue from s_ in steps of the current dt (t_base, step_base:
// step n ends at t_base + (n - step_base) dt); a new integrator starts its proposal h at dt; the
// energy check's reference (the initial energy and the largest |W_ext|, E_mech - W_ext growing
// beyond them is a blow-up) is taken anew at s_ by the next step, since the mechanical energy
// of the old model is not that of the new one (EI x 200 at t = 3 on the spaghetti was reported
// as "energy was created"). Counters and contact records are kept.
void InspectSession::conform(SimulatorMemo& m, double wasDt, SolverSpec::Integrator was) const {
  const SolverSpec::Integrator now = model().solver.integrator;
  if (now != was) m.h = sim_->dt();
  if (sim_->dt() != wasDt || now != was) {
    m.tBase = s_.t;
    m.stepBase = s_.step;
  }
  // Generalized-alpha's algorithmic acceleration approximates qdd a fraction of the step
  // (alpha_m - alpha_f) h away from t: of another dt it is not this run's; it restarts at qdd.
  if (sim_->dt() != wasDt) m.alphaAcc.resize(0);
  m.started = false;
  // An engaged stop's sub-steps come from its frequency at the engagement: the model (its
  // stiffness, the beams' inertia) may have changed, so the simulator takes it again here.
  for (const int open : m.open)
    if (open >= 0) m.contacts[static_cast<std::size_t>(open)].omega = 0.0;
}

void InspectSession::reset() {
  sim_ = buildSimulator(*scene_, dyn_);
  s_ = dyn_->initialState();
  clearHistory();
  track_.clear();
  track_.sample(*dyn_, s_, true);
}

std::string InspectSession::set(const std::string& path, const std::string& value) {
  std::vector<std::string> sets = sets_;
  sets.push_back(path + "=" + value);
  Built b = build(sets, text_, file_);
  const std::string change = layoutChange(scene_->spec, b.scene->spec);
  const SolverSpec& now = b.dyn->model().solver;
  // A state past t_end would be one that no run of the new scene reaches (and that `load`
  // refuses): the end cannot move before the state.
  if (change.empty() && now.tEnd < s_.t)
    throw CommandError(
        fmt::format("set {} = {}: t_end = {:g} lies before the current t = {:.6g} "
                    "(use back, reset or load to go back first)",
                    path, value, now.tEnd, s_.t));
  SimulatorMemo memo;
  sim_->save(memo);
  // The step in use (dt = "auto" resolves it in the simulator).
  const double oldDt = sim_->dt();
  const SolverSpec::Integrator oldIntegrator = model().solver.integrator;
  sets_ = std::move(sets);
  adopt(std::move(b));
  if (!change.empty()) {
    s_ = dyn_->initialState();
    clearHistory();
    track_.clear();
    track_.sample(*dyn_, s_, true);
    return fmt::format(
        "set {} = {}: this changes {}, so the state of the old model means nothing in the new "
        "one: rebuilt the model and restarted at t = 0 (the back history is cleared; `load` a "
        "checkpoint of the old model to return to it)",
        path, value, change);
  }
  conform(memo, oldDt, oldIntegrator);
  sim_->restore(memo);
  ++generation_;
  std::string msg = fmt::format(
      "set {} = {}: rebuilt the model; kept the state (t = {:.6g}, step {}), the contact records, "
      "the energy history and {} states to step back; the new value acts from here on",
      path, value, s_.t, s_.step, count_);
  if (sim_->finished(s_))
    msg += fmt::format("; t is at t_end = {}, the run is finished", roundTrip(now.tEnd));
  return msg;
}

Checkpoint InspectSession::checkpoint() const {
  Checkpoint c;
  c.sceneFile = file_;
  c.sceneText = text_;
  c.sets = sets_;
  c.state = s_;
  sim_->save(c.memo);
  c.energyStride = track_.stride();
  c.energyScale = track_.scale();
  c.energy = track_.energy();
  c.energySteps = track_.steps();
  return c;
}

void InspectSession::save(const std::string& file) const {
  writeCheckpoint(file, checkpoint());
}

std::string InspectSession::load(const std::string& file) {
  Checkpoint c = readCheckpoint(file);
  const bool same = c.sceneText == text_ && c.sets == sets_;
  // Build the checkpoint's own model (even when it is the session's: the simulator is fresh).
  Built b = build(c.sets, c.sceneText, c.sceneFile);
  // Every field against the model the checkpoint's own scene builds (tools/inspect/checkpoint.hpp).
  try {
    checkCheckpoint(c, *b.dyn, *b.sim);
  } catch (const CheckpointError& e) {
    throw CheckpointError(file + ": " + e.what());
  }
  try {
    b.sim->restore(c.memo);
    OverlayTrack track(4000);
    track.assign(c.energyStride, c.energyScale, c.energy, c.energySteps);
    track_ = std::move(track);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(file + ": " + e.what());
  }
  file_ = c.sceneFile;
  text_ = std::move(c.sceneText);
  sets_ = std::move(c.sets);
  adopt(std::move(b));
  s_ = std::move(c.state);
  clearHistory();
  return fmt::format(
      "loaded {}: t = {:.6g}, step {}, {} contact records{}", file, s_.t, s_.step,
      sim_->contacts().size(),
      same ? ""
           : fmt::format("; rebuilt the model from the checkpoint's scene ({}, {} overrides)",
                         file_, sets_.size()));
}

}  // namespace efgsim
