#include "tools/study/case_run.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cmath>
#include <fmt/format.h>

#include "engine/dynamics.hpp"
#include "engine/number_text.hpp"
#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "engine/static_solver.hpp"
#include "tools/common/history_writer.hpp"
#include "tools/common/input_error.hpp"
#include "tools/scene/run_setup.hpp"

namespace efgsim {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::size_t columnIndex(const std::vector<std::string>& columns, const Metric& m,
                        const Scene& scene) {
  const auto it = std::find(columns.begin(), columns.end(), m.column);
  if (it == columns.end()) {
    std::string list;
    for (const auto& c : columns) list += (list.empty() ? "" : ", ") + c;
    throw InputError(
        "--metric " + m.text, "",
        fmt::format("no column '{}' in {}; the columns are: {}", m.column, scene.file, list));
  }
  return static_cast<std::size_t>(it - columns.begin());
}

CaseResult runStaticCase(const Scene& scene, const Model& model, const std::vector<Metric>& metrics,
                         CaseResult r) {
  std::vector<std::string> names;
  for (const Beam& b : model.beams) names.push_back(b.name);
  const std::vector<std::string> columns = staticColumns(names);
  std::vector<std::size_t> index;
  for (const Metric& m : metrics) {
    if (m.kind != Metric::Kind::Static)
      throw InputError("--metric " + m.text, "",
                       scene.file + " is a static scene: metrics are BEAM.start|end.u|v|phi");
    index.push_back(columnIndex(columns, m, scene));
  }
  const auto t0 = Clock::now();
  const StaticResult s = solveStatic(model);
  r.wallRun = since(t0);
  r.iterations = s.iterations;
  r.unknowns = model.freeSize + model.lagrangeCount();
  if (!s.converged) {
    r.ok = false;
    r.message = s.message;
    r.missing.assign(metrics.size(), "the solver failed");
    return r;
  }
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    const std::size_t c = index[k];
    const Beam& b = model.beams[c / 6];
    const Eigen::Vector3d f = fieldAt(b, s.d, (c % 6) < 3 ? 0.0 : b.length);
    r.values[k] = {f[static_cast<Eigen::Index>(c % 3)]};
  }
  return r;
}

// A time the steps land on, with the metric and sample it fills from the history column.
struct Slot {
  double t;
  std::size_t metric, sample, column;
};

// The landing times of a dynamic case's metrics (COLUMN@T: one; rms:COLUMN: kRmsIntervals + 1
// over the run), sorted by time; sizes r.values. Refuses a metric that does not fit the scene.
std::vector<Slot> planSlots(const Scene& scene, const Model& model,
                            const std::vector<Metric>& metrics, CaseResult& r) {
  const double tEnd = model.solver.tEnd;
  const std::vector<std::string> columns = HistoryWriter::columns(model);
  std::vector<Slot> slots;
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    const Metric& m = metrics[k];
    switch (m.kind) {
      case Metric::Kind::Static:
        throw InputError("--metric " + m.text, "",
                         scene.file + " is a dynamic scene: use COLUMN@T, rms:COLUMN or contactN");
      case Metric::Kind::ColumnAt:
        if (m.t > tEnd)
          throw InputError(
              "--metric " + m.text, "",
              fmt::format("T = {} lies beyond t_end = {}", roundTrip(m.t), roundTrip(tEnd)));
        slots.push_back({m.t, k, 0, columnIndex(columns, m, scene)});
        r.values[k].assign(1, NAN);
        break;
      case Metric::Kind::Rms: {
        const std::size_t c = columnIndex(columns, m, scene);
        for (int i = 0; i <= kRmsIntervals; ++i)
          slots.push_back({tEnd * i / kRmsIntervals, k, static_cast<std::size_t>(i), c});
        r.values[k].assign(kRmsIntervals + 1, NAN);
        break;
      }
      case Metric::Kind::Contact:
        if (model.joints.empty())
          throw InputError("--metric " + m.text, "", scene.file + " has no joint, so no contacts");
        break;
    }
  }
  std::sort(slots.begin(), slots.end(), [](const Slot& a, const Slot& b) { return a.t < b.t; });
  return slots;
}

// Runs the case to t_end, the steps landing on the slots' times, each filling its values from
// the history's row there. A failed step ends the run with r.ok = false. Returns the last state.
State integrateCase(const Dynamics& dyn, Simulator& sim, const std::vector<Slot>& slots,
                    CaseResult& r) {
  auto fill = [&](double t, const State& s) {
    const Observables o = observe(dyn, s);
    const std::vector<double> v = HistoryWriter::values(s, o);
    for (const Slot& sl : slots)
      if (sl.t == t) r.values[sl.metric][sl.sample] = v[sl.column];
  };
  State s = dyn.initialState();
  fill(0.0, s);
  std::vector<double> times;
  for (const Slot& sl : slots)
    if (sl.t > 0.0 && (times.empty() || times.back() != sl.t)) times.push_back(sl.t);
  const std::vector<double> landing = times;
  sim.setLandingTimes(times, [&](std::size_t k, const State& st) { fill(landing[k], st); });
  const auto t0 = Clock::now();
  while (!sim.finished(s))
    if (!sim.advance(s)) {
      r.ok = false;
      r.message = sim.failure().message;
      break;
    }
  r.wallRun = since(t0);
  return s;
}

// The contactN metrics (the start of the N-th contact) and why a value is missing.
void contactMetrics(const Simulator& sim, const std::vector<Metric>& metrics, CaseResult& r) {
  for (std::size_t k = 0; k < metrics.size(); ++k) {
    const Metric& m = metrics[k];
    if (m.kind == Metric::Kind::Contact) {
      const auto& c = sim.contacts();
      if (static_cast<std::size_t>(m.contact) <= c.size())
        r.values[k] = {c[static_cast<std::size_t>(m.contact - 1)].tStart};
      else
        r.missing[k] = fmt::format("only {} contacts in the run", c.size());
    } else if (!r.ok) {
      r.missing[k] = "the solver failed";
    }
  }
}

}  // namespace

CaseResult runCase(const Scene& scene, const std::vector<Metric>& metrics) {
  CaseResult r;
  for (const Metric& m : metrics) r.metrics.push_back(m.text);
  r.values.assign(metrics.size(), {});
  r.missing.assign(metrics.size(), "");
  const auto tb = Clock::now();
  const Model model = buildModel(scene);
  if (model.solver.kind == SolverKind::Static) {
    r.wallBuild = since(tb);
    return runStaticCase(scene, model, metrics, std::move(r));
  }
  const std::shared_ptr<const Dynamics> dynamics = buildDynamics(scene, model);
  // The simulator (with dt = "auto" its stability estimate) is part of the build cost.
  const std::unique_ptr<Simulator> simulator = buildSimulator(scene, dynamics);
  r.wallBuild = since(tb);
  r.unknowns = dynamics->size();
  r.tEnd = model.solver.tEnd;
  const std::vector<Slot> slots = planSlots(scene, model, metrics, r);
  const State s = integrateCase(*dynamics, *simulator, slots, r);
  r.steps = s.step;
  // Generalized-alpha: each Newton residual is one right-hand side, and its iterations are
  // the study's newton_iterations (as the static solver's).
  r.rhsEvaluations =
      simulator->implicit() ? simulator->newtonCounts().residuals : simulator->rhsEvaluations();
  if (simulator->implicit()) r.iterations = simulator->newtonCounts().iterations;
  contactMetrics(*simulator, metrics, r);
  return r;
}

nlohmann::json toJson(const CaseResult& r) {
  nlohmann::json j;
  j["metrics"] = r.metrics;
  j["t_end"] = r.tEnd;
  j["ok"] = r.ok;
  j["message"] = r.message;
  // Values in round-trip precision; a missing value is null.
  nlohmann::json values = nlohmann::json::array();
  for (const auto& v : r.values) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
    values.push_back(a);
  }
  j["values"] = values;
  j["missing"] = r.missing;
  j["wall_build_s"] = r.wallBuild;
  j["wall_run_s"] = r.wallRun;
  j["steps"] = r.steps;
  j["rhs_evaluations"] = r.rhsEvaluations;
  j["newton_iterations"] = r.iterations;
  j["unknowns"] = r.unknowns;
  return j;
}

namespace {

// A count of case.json: a JSON integer in [0, hi]. get<long>() of 1e300 would be undefined
// behaviour (found by fuzz/study_fuzz_target.cpp), of a negative or fractional number wrong.
long countField(const nlohmann::json& j, const char* key, long hi) {
  const nlohmann::json& v = j.at(key);
  if (!v.is_number_integer() ||
      (v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(hi)) ||
      (!v.is_number_unsigned() && (v.get<long>() < 0 || v.get<long>() > hi)))
    throw std::runtime_error(std::string(key) + ": expected a count, an integer in [0, " +
                             std::to_string(hi) + "], not " + v.dump());
  return v.get<long>();
}

}  // namespace

CaseResult caseFromJson(const nlohmann::json& j) {
  CaseResult r;
  r.metrics = j.at("metrics").get<std::vector<std::string>>();
  r.tEnd = j.at("t_end").get<double>();
  r.ok = j.at("ok").get<bool>();
  r.message = j.at("message").get<std::string>();
  for (const auto& a : j.at("values")) {
    std::vector<double> v;
    for (const auto& x : a) v.push_back(x.is_null() ? NAN : x.get<double>());
    r.values.push_back(std::move(v));
  }
  r.missing = j.at("missing").get<std::vector<std::string>>();
  r.wallBuild = j.at("wall_build_s").get<double>();
  r.wallRun = j.at("wall_run_s").get<double>();
  r.steps = countField(j, "steps", LONG_MAX);
  r.rhsEvaluations = countField(j, "rhs_evaluations", LONG_MAX);
  r.iterations = countField(j, "newton_iterations", LONG_MAX);
  r.unknowns = static_cast<int>(countField(j, "unknowns", INT_MAX));
  if (r.missing.size() != r.values.size() || r.metrics.size() != r.values.size())
    throw std::runtime_error("metrics, values and missing differ in length");
  return r;
}

}  // namespace efgsim
