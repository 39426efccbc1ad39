#include "tools/efgsim/dynamic_run.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/dynamics.hpp"
#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "tools/scene/run_setup.hpp"
#include "tools/common/history_writer.hpp"
#include "tools/common/interrupt.hpp"
#include "tools/common/output_files.hpp"
#include "tools/common/progress_bar.hpp"
#include "tools/efgsim/static_report.hpp"
#include "tools/efgsim/step_report.hpp"
#include "tools/common/messages.hpp"

#include <algorithm>
#include <memory>

namespace efgsim {
namespace {

constexpr long kDefaultRows = 2000;

// When to write a history row: every output_dt, or every step up to 2000 rows, then every
// k-th step so that about 2000 rows cover the run. The k-th output time is k * every, from an
// integer count (no accumulated sum), and the next count is computed from t in one step: an
// interval far below the step (output_dt = 1e-300) costs nothing and cannot stall the run.
struct OutputSchedule {
  double every = 0.0;  // > 0: output interval [time]
  long stride = 1;     // else: every stride-th step
  double next = 1.0;   // index of the next output time next * every (an integer, as a double:
                       // t / every may exceed any long)

  static OutputSchedule make(const SolverSpec& s) {
    OutputSchedule o;
    if (s.outputDt > 0.0) {
      o.every = s.outputDt;
    } else if (s.integrator != SolverSpec::Integrator::DormandPrince54) {  // constant steps
      const long steps = static_cast<long>(std::ceil(s.tEnd / s.dt - 1e-9));
      o.stride = std::max(1L, (steps + kDefaultRows - 1) / kDefaultRows);
    } else {
      o.every = s.tEnd / kDefaultRows;
    }
    return o;
  }
  // A row at the first step at or after each output time.
  bool due(const State& s, double dt) {
    if (every <= 0.0) return s.step % stride == 0;
    const double tol = 1e-9 * dt;
    if (s.t < next * every - tol) return false;
    next = std::max(next + 1.0, std::floor((s.t + tol) / every) + 1.0);
    return true;
  }
};

// An output interval below the step cannot give rows between steps: the rule above (the first
// step at or after each output time) then writes a row at every step. Said, not refused: with
// dt = "auto" the step is known only now, after the build, so a scene could not be written that
// is valid for every step the estimate may choose.
void noteOutputBelowStep(const Scene& scene, const SolverSpec& spec) {
  if (spec.outputDt > 0.0 && spec.outputDt < spec.dt)
    printError(
        "efgsim: {}: solver.output_dt = {:g} is below the step dt = {:g}{}: history.csv "
        "gets a row at every step (as with output_dt = dt)\n",
        scene.file, spec.outputDt, spec.dt, spec.autoDt ? " (auto)" : "");
}

// One dynamic run: the stages of runDynamic and the state they share. Built once the history is
// open; integrate() runs the time loop, then summary() and finish() write and report the end.
struct DynamicRun {
  const Scene& scene;
  const Model& model;
  const Dynamics& dyn;
  Simulator& sim;
  const SolverSpec& spec;  // the step in use (solver.dt = "auto" resolved)
  HistoryWriter& history;
  std::vector<double> shapeTimes;  // sorted by integrate()
  State s;

  DynamicRun(const Scene& scene_, const Model& model_, const Dynamics& dyn_, Simulator& sim_,
             HistoryWriter& history_, std::vector<double> shapeTimes_)
      : scene(scene_),
        model(model_),
        dyn(dyn_),
        sim(sim_),
        spec(sim_.solver()),
        history(history_),
        shapeTimes(std::move(shapeTimes_)),
        s(dyn_.initialState()) {}

  // Energy drift while no load acts: relative to the mechanical energy when the loads stopped.
  double eRef = NAN, maxDrift = 0.0;
  // With gravity E_kin + E_strain + E_gravity can be 0 throughout (a pendulum released from
  // rest): the drift is the largest deviation relative to the largest |E_gravity| of the run.
  double maxDeviation = 0.0, energyScale = 0.0;
  std::vector<double> maxResidual = std::vector<double>(model.joints.size(), 0.0);
  long recordedStep = -1;
  std::size_t nextShape = 0;
  std::string shapes = "t,beam,s,x,y,u,v,phi\n";
  // The end of the loop: ok = no step failed; stopped = a Ctrl-C ended it early.
  bool ok = true;
  bool stopped = false;
  double wall = 0.0;
  Observables last;

  // A history row for st, and the statistics over the rows: the largest residual of each joint
  // and the energy drift since the loads stopped.
  Observables record(const State& st) {
    recordedStep = st.step;
    const Observables o = observe(dyn, st, true);  // with the named supports' reactions
    for (std::size_t k = 0; k < o.joints.size(); ++k)
      maxResidual[k] = std::max(maxResidual[k], o.joints[k].residual);
    history.row(st, o);
    if (!dyn.loadsActive(st.t)) {
      const double mech = o.mechanical();
      if (std::isnan(eRef)) eRef = mech;
      if (model.hasGravity) {
        maxDeviation = std::max(maxDeviation, std::abs(mech - eRef));
        energyScale = std::max({energyScale, std::abs(eRef), std::abs(o.gravity)});
      } else if (std::abs(eRef) > 0.0) {
        maxDrift = std::max(maxDrift, std::abs(mech - eRef) / std::abs(eRef));
      }
    } else {
      eRef = NAN;
    }
    return o;
  }

  // The deformed centerlines (shapes.csv rows) of every shape time that st reaches.
  void shapeDue(const State& st) {
    Eigen::VectorXd full(model.fullSize);
    while (nextShape < shapeTimes.size() && st.t >= shapeTimes[nextShape] - 1e-9 * spec.dt) {
      dyn.expand(st.q, full);
      shapes += deformedRows(model, full, fmt::format("{:.17g},", st.t));
      ++nextShape;
    }
  }

  // The time loop: steps until t_end, a failed step, a Ctrl-C or a history that cannot be
  // written, with a history row at each output time and at the end. Sets ok, stopped, wall, last.
  void integrate() {
    OutputSchedule schedule = OutputSchedule::make(spec);
    ProgressBar bar("efgsim run");
    std::sort(shapeTimes.begin(), shapeTimes.end());
    const auto t0 = std::chrono::steady_clock::now();
    last = record(s);
    shapeDue(s);
    // A history that cannot be written (a full disk) stops the run: its rows are the result.
    while (!sim.finished(s) && !interrupted() && history.ok()) {
      if (!sim.advance(s)) {
        ok = false;
        break;
      }
      const bool final = sim.finished(s);
      if (nextShape < shapeTimes.size()) shapeDue(s);
      if (schedule.due(s, spec.dt) || final) last = record(s);
      bar.update(s.t / spec.tEnd, fmt::format("t = {:.4g}/{:g}, {} steps", s.t, spec.tEnd, s.step));
    }
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    bar.done();
    stopped = ok && interrupted() && !sim.finished(s);
    // The last good state (after a failure) or the state at the stop closes the history, unless
    // the loop wrote its row already (a failed step leaves the state of the last row written).
    if ((!ok || stopped) && recordedStep != s.step) last = record(s);
  }

  // summary.json: the run's status, solver, counts, final energies and momenta.
  nlohmann::json summary(const StepLimit& limit) const {
    nlohmann::json j;
    j["scene"] = scene.file;
    j["kind"] = "dynamic";
    j["status"] = !ok             ? "failed"
                  : !history.ok() ? "output_failed"
                  : stopped       ? "interrupted"
                                  : "completed";
    j["integrator"] = sim.integratorName();
    j["dt"] = spec.dt;  // the step used, also when solver.dt = "auto"
    j["dt_auto"] = model.solver.autoDt;
    if (spec.integrator == SolverSpec::Integrator::DormandPrince54) {
      j["rtol"] = spec.rtol;
      j["atol"] = spec.atol;
      j["rejected_steps"] = sim.rejectedSteps();
    }
    if (sim.implicit()) addNewton(j);
    j["dofs"] = dyn.size();
    j["steps"] = s.step;
    // Generalized-alpha: each residual is one evaluation of the right-hand side.
    j["rhs_evals"] = sim.implicit() ? sim.newtonCounts().residuals : sim.rhsEvaluations();
    j["t_end"] = s.t;
    j["wall_s"] = wall;
    j["steps_per_s"] = wall > 0.0 ? static_cast<double>(s.step) / wall : 0.0;
    // The base step's stability limit at t = 0 (engine/step_limit.hpp) and its frequency.
    auto finiteOrNull = [](double v) {
      return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
    };
    j["stable_dt_at_start"] = finiteOrNull(limit.limit());
    j["omega_max_at_start"] = finiteOrNull(limit.omegaMax);
    j["history_rows"] = history.rows();
    if (!history.ok()) j["history_error"] = history.error();
    j["final"] = {{"E_kin", last.kinetic},
                  {"E_strain", last.elastic()},
                  {"E_stop", last.stop},
                  {"W_ext", last.work},
                  {"E_total", last.total()}};
    if (model.hasGravity) j["final"]["E_gravity"] = last.gravity;
    j["final"]["P"] = {last.momentum.x(), last.momentum.y()};
    j["final"]["H_z"] = last.angularMomentum;
    if (std::isnan(eRef))
      j["max_energy_drift_no_load"] = nullptr;
    else
      j["max_energy_drift_no_load"] =
          model.hasGravity ? (energyScale > 0.0 ? maxDeviation / energyScale : 0.0) : maxDrift;
    j["substeps"] = sim.substeps();
    addJointsAndFailure(j);
    return j;
  }

  // summary.json's generalized-alpha settings and Newton counts (totals and per step).
  void addNewton(nlohmann::json& j) const {
    const AlphaCoefficients c = alphaCoefficients(spec.rhoInf);
    j["rho_inf"] = spec.rhoInf;
    j["alpha_m"] = c.alphaM;
    j["alpha_f"] = c.alphaF;
    j["beta"] = c.beta;
    j["gamma"] = c.gamma;
    j["newton_tolerance"] = spec.tolerance;
    j["newton_max_iterations"] = spec.maxIterations;
    j["newton_update"] = spec.newtonUpdate == SolverSpec::NewtonUpdate::Full ? "full" : "modified";
    const NewtonCounts& n = sim.newtonCounts();
    const double steps = static_cast<double>(std::max(1L, n.steps));
    j["newton"] = {{"steps", n.steps},
                   {"iterations", n.iterations},
                   {"residuals", n.residuals},
                   {"tangents", n.tangents},
                   {"factorizations", n.factorizations},
                   {"halvings", n.halvings},
                   {"iterations_per_step", static_cast<double>(n.iterations) / steps},
                   {"residuals_per_step", static_cast<double>(n.residuals) / steps},
                   {"factorizations_per_step", static_cast<double>(n.factorizations) / steps}};
  }

  // summary.json's end-stop contacts and largest joint residual (with joints) and the failed
  // step (after a failure).
  void addJointsAndFailure(nlohmann::json& j) const {
    nlohmann::json contacts = nlohmann::json::array();
    for (const Contact& c : sim.contacts())
      contacts.push_back(
          {{"joint", model.joints[c.joint].name},
           {"end", c.side > 0 ? "end" : "start"},
           {"start_time", c.tStart},
           {"end_time", c.tEnd >= 0.0 ? nlohmann::json(c.tEnd) : nlohmann::json(nullptr)},
           {"peak_force", c.peakForce},
           {"peak_penetration", c.peakPenetration},
           {"t_peak", c.tPeak >= 0.0 ? nlohmann::json(c.tPeak) : nlohmann::json(nullptr)},
           {"impulse", c.impulse},
           {"step", c.step}});
    if (!model.joints.empty()) {
      j["contacts"] = contacts;
      double worst = 0.0;
      for (std::size_t k = 0; k < model.joints.size(); ++k) worst = std::max(worst, maxResidual[k]);
      j["max_joint_residual"] = worst;
    }
    if (!ok) {
      const StepFailure& f = sim.failure();
      j["failure"] = {{"message", f.message},
                      {"t", f.t},
                      {"step", f.step},
                      {"suggested_dt", std::isfinite(f.suggestedDt) ? nlohmann::json(f.suggestedDt)
                                                                    : nlohmann::json(nullptr)}};
    }
  }

  // Writes summary.json (and shapes.csv) and reports how the run ended: the exit status.
  int finish(const std::filesystem::path& out, const nlohmann::json& j) const {
    // What history.csv holds, for the messages after a failure.
    const std::string kept =
        history.rows() > 0
            ? fmt::format("{} keeps the {} complete rows up to t = {}", history.path().string(),
                          history.rows(), history.lastTime())
            : fmt::format("no {} was written", history.path().string());
    try {
      StagedOutput files(out);
      files.add("summary.json",
                j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
      if (!shapeTimes.empty()) files.add("shapes.csv", shapes);
      files.commit();
    } catch (const OutputError& e) {
      printError("efgsim: {}\nefgsim: {}\n", e.what(), kept);
      return kExitOutput;
    }
    if (!history.ok()) {
      printError("efgsim: {}; the run stopped at t = {}\nefgsim: {}\n", history.error(), s.t, kept);
      return kExitOutput;
    }
    if (stopped) {
      printError("efgsim: interrupted at t = {}; {}; summary.json says \"interrupted\"\n", s.t,
                 kept);
      return kExitInterrupted;
    }
    if (!ok) {
      printError("efgsim: {}: the run failed: {}\n", scene.file, sim.failure().message);
      printError("efgsim: the history up to t = {} is in {}\n", s.t,
                 (out / "history.csv").string());
      return kExitSolver;
    }
    reportCompleted(out);
    return kExitDone;
  }

  // stdout after a completed run: steps, speed, final energy, the contacts and the files.
  void reportCompleted(const std::filesystem::path& out) const {
    fmt::print("{}: {} steps of {} to t = {:g} in {:.2f} s ({:.0f} steps/s); E_total = {:.6g}\n",
               scene.file, s.step, sim.integratorName(), s.t, wall,
               wall > 0 ? static_cast<double>(s.step) / wall : 0.0, last.total());
    if (sim.implicit()) {
      const NewtonCounts& n = sim.newtonCounts();
      const double steps = static_cast<double>(std::max(1L, n.steps));
      fmt::print(
          "newton: {:.3g} iterations, {:.3g} residuals and {:.3g} factorizations per step "
          "({} implicit steps, {} factorizations in all)\n",
          static_cast<double>(n.iterations) / steps, static_cast<double>(n.residuals) / steps,
          static_cast<double>(n.factorizations) / steps, n.steps, n.factorizations);
    }
    for (const Contact& c : sim.contacts())
      fmt::print(
          "contact: joint {} at the rail's {}, t = {:.4f} to {}, peak force {:.4g}, impulse "
          "{:.4g}\n",
          model.joints[c.joint].name, c.side > 0 ? "end" : "start", c.tStart,
          c.tEnd >= 0.0 ? fmt::format("{:.4f}", c.tEnd) : std::string("(still engaged)"),
          c.peakForce, c.impulse);
    fmt::print("wrote {} and {}\n", (out / "history.csv").string(),
               (out / "summary.json").string());
  }
};

}  // namespace

int runDynamic(const Scene& scene, const Model& model, const std::filesystem::path& out,
               std::vector<double> shapeTimes) {
  const std::shared_ptr<const Dynamics> dynamics = buildDynamics(scene, model);
  const std::unique_ptr<Simulator> simulator = buildSimulator(scene, dynamics);
  Simulator& sim = *simulator;
  const SolverSpec& spec = sim.solver();  // the step in use (solver.dt = "auto" resolved)
  reportStep(sim, model.solver);
  noteOutputBelowStep(scene, spec);
  const StepLimit limit = sim.initialLimit();

  prepareOutputDir(out);
  // From here on a Ctrl-C stops the run at the next step and the outputs are finished with
  // what is complete (tools/common/interrupt.hpp).
  DeferInterrupts defer;
  HistoryWriter history(out, model);
  DynamicRun run(scene, model, *dynamics, sim, history, std::move(shapeTimes));
  run.integrate();
  history.finish();
  return run.finish(out, run.summary(limit));
}

}  // namespace efgsim
