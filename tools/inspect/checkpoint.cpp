#include "tools/inspect/checkpoint.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tools/common/output_files.hpp"

namespace efgsim {
namespace {

using nlohmann::json;
constexpr const char* kFormat = "efgsim-checkpoint";
// Version 2: contact records with their depth, peak time, impulse, base step and frequency
// (events, issue 14); a version 1 file lacks what continues an open contact bit for bit.
// Version 3: generalized-alpha's algorithmic acceleration (alpha_acc, of the state at alpha_t),
// where its iteration matrix was assembled (alpha_tangent_q, alpha_tangent_h) and Newton counts. A
// version 2 file (of RK4 or dopri5: written before generalized-alpha) is still read, with neither.
constexpr int kVersion = 3;
constexpr int kOldestVersion = 2;

// A double as a C99 hex float ("0x1.8p+1"): exact, and read back exactly by strtod.
std::string hex(double x) {
  return fmt::format("{:a}", x);
}

double unhex(const json& j, const char* what) {
  if (!j.is_string()) throw CheckpointError(std::string(what) + ": expected a hex-float string");
  const std::string& s = j.get_ref<const std::string&>();
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    throw CheckpointError(std::string(what) + ": '" + s + "' is not a number");
  return x;
}

json vec(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(hex(v[i]));
  return a;
}

Eigen::VectorXd unvec(const json& j, const char* what) {
  if (!j.is_array()) throw CheckpointError(std::string(what) + ": expected an array");
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = unhex(j[i], what);
  return v;
}

const json& field(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key))
    throw CheckpointError(std::string("missing '") + key + "'");
  return j.at(key);
}

// An integer that a long holds (a JSON number beyond it would wrap in get<long>).
long integerValue(const json& v, const std::string& what) {
  if (!v.is_number_integer() ||
      (v.is_number_unsigned() &&
       v.get<unsigned long long>() > static_cast<unsigned long long>(LONG_MAX)))
    throw CheckpointError(what + ": expected an integer");
  return v.get<long>();
}

long integer(const json& j, const char* key) {
  return integerValue(field(j, key), key);
}

// An integer in [lo, hi], checked before it is narrowed to an int.
int smallInteger(const json& v, const std::string& what, long lo, long hi) {
  const long x = integerValue(v, what);
  if (x < lo || x > hi)
    throw CheckpointError(fmt::format("{}: {} is not in [{}, {}]", what, x, lo, hi));
  return static_cast<int>(x);
}

// Version 3: generalized-alpha's memory (empty alpha_acc: none yet, or another integrator).
void readAlpha(const json& m, SimulatorMemo& memo) {
  memo.alphaAcc = unvec(field(m, "alpha_acc"), "simulator.alpha_acc");
  memo.alphaT = unhex(field(m, "alpha_t"), "simulator.alpha_t");
  memo.alphaTangent.q = unvec(field(m, "alpha_tangent_q"), "simulator.alpha_tangent_q");
  memo.alphaTangent.h = unhex(field(m, "alpha_tangent_h"), "simulator.alpha_tangent_h");
  const json& n = field(m, "newton");
  auto count = [&](const char* key) {
    if (!n.is_object() || !n.contains(key))
      throw CheckpointError(std::string("simulator.newton.") + key + ": missing");
    return integerValue(n.at(key), std::string("simulator.newton.") + key);
  };
  memo.newton.steps = count("steps");
  memo.newton.iterations = count("iterations");
  memo.newton.residuals = count("residuals");
  memo.newton.tangents = count("tangents");
  memo.newton.factorizations = count("factorizations");
  memo.newton.halvings = count("halvings");
}

}  // namespace

void writeCheckpoint(const std::filesystem::path& path, const Checkpoint& c) {
  json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["scene_file"] = c.sceneFile;
  j["scene_text"] = c.sceneText;
  j["sets"] = c.sets;
  j["state"] = {{"t", hex(c.state.t)},
                {"step", c.state.step},
                {"work", hex(c.state.work)},
                {"q", vec(c.state.q)},
                {"qdot", vec(c.state.qdot)}};
  json contacts = json::array();
  for (const Contact& k : c.memo.contacts)
    contacts.push_back({{"joint", k.joint},
                        {"side", k.side},
                        {"t_start", hex(k.tStart)},
                        {"t_end", hex(k.tEnd)},
                        {"peak_force", hex(k.peakForce)},
                        {"peak_penetration", hex(k.peakPenetration)},
                        {"t_peak", hex(k.tPeak)},
                        {"impulse", hex(k.impulse)},
                        {"step", k.step},
                        {"omega", hex(k.omega)}});
  j["simulator"] = {{"h", hex(c.memo.h)},
                    {"t_base", hex(c.memo.tBase)},
                    {"step_base", c.memo.stepBase},
                    {"rejected", c.memo.rejected},
                    {"substeps", c.memo.substeps},
                    {"rhs_evaluations", c.memo.rhsEvaluations},
                    {"started", c.memo.started},
                    {"energy0", hex(c.memo.energy0)},
                    {"max_work", hex(c.memo.maxWork)},
                    {"start_work", hex(c.memo.startWork)},
                    {"contacts", contacts},
                    {"open", c.memo.open},
                    {"alpha_acc", vec(c.memo.alphaAcc)},
                    {"alpha_t", hex(c.memo.alphaT)},
                    {"alpha_tangent_q", vec(c.memo.alphaTangent.q)},
                    {"alpha_tangent_h", hex(c.memo.alphaTangent.h)},
                    {"newton",
                     {{"steps", c.memo.newton.steps},
                      {"iterations", c.memo.newton.iterations},
                      {"residuals", c.memo.newton.residuals},
                      {"tangents", c.memo.newton.tangents},
                      {"factorizations", c.memo.newton.factorizations},
                      {"halvings", c.memo.newton.halvings}}}};
  j["energy_history"] = {{"stride", c.energyStride},
                         {"scale", hex(c.energyScale)},
                         {"energy", c.energy},
                         {"steps", c.energySteps}};
  const std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
  if (path.filename().empty()) throw OutputError("save: '" + path.string() + "' names no file");
  StagedOutput out(dir);
  out.add(path.filename().string(), j.dump(1, ' ', false, json::error_handler_t::replace) + "\n");
  out.commit();
}

// A checkpoint is a regular file of at most this size: `load /dev/zero` read forever, a FIFO
// without a writer would block the session (found by the inspect fuzzer's dictionary).
constexpr std::size_t kMaxCheckpointBytes = std::size_t{256} << 20;

Checkpoint readCheckpoint(const std::filesystem::path& path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st))
    throw CheckpointError(path.string() + ": not a regular file (a checkpoint is one)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path.string() + ": cannot open the checkpoint");
  std::ostringstream text;
  char chunk[65536];
  std::size_t total = 0;
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    total += static_cast<std::size_t>(in.gcount());
    if (total > kMaxCheckpointBytes)
      throw CheckpointError(fmt::format("{}: larger than {} MiB, not a checkpoint", path.string(),
                                        kMaxCheckpointBytes >> 20));
    text.write(chunk, in.gcount());
  }
  try {
    const json j = json::parse(text.str());
    if (!j.is_object() || j.value("format", "") != kFormat)
      throw CheckpointError("not an efgsim checkpoint (no \"format\": \"efgsim-checkpoint\")");
    const long version = integer(j, "version");
    if (version < kOldestVersion || version > kVersion)
      throw CheckpointError(fmt::format("version {} (this efgsim reads versions {} to {})", version,
                                        kOldestVersion, kVersion));
    Checkpoint c;
    c.sceneFile = field(j, "scene_file").get<std::string>();
    c.sceneText = field(j, "scene_text").get<std::string>();
    c.sets = field(j, "sets").get<std::vector<std::string>>();
    const json& s = field(j, "state");
    c.state.t = unhex(field(s, "t"), "state.t");
    c.state.step = integer(s, "step");
    c.state.work = unhex(field(s, "work"), "state.work");
    c.state.q = unvec(field(s, "q"), "state.q");
    c.state.qdot = unvec(field(s, "qdot"), "state.qdot");
    if (c.state.q.size() != c.state.qdot.size())
      throw CheckpointError("state.q and state.qdot differ in length");
    const json& m = field(j, "simulator");
    c.memo.h = unhex(field(m, "h"), "simulator.h");
    c.memo.tBase = unhex(field(m, "t_base"), "simulator.t_base");
    c.memo.stepBase = integer(m, "step_base");
    c.memo.rejected = integer(m, "rejected");
    c.memo.substeps = integer(m, "substeps");
    c.memo.rhsEvaluations = integer(m, "rhs_evaluations");
    if (!field(m, "started").is_boolean())
      throw CheckpointError("simulator.started: expected true or false");
    c.memo.started = field(m, "started").get<bool>();
    c.memo.energy0 = unhex(field(m, "energy0"), "simulator.energy0");
    c.memo.maxWork = unhex(field(m, "max_work"), "simulator.max_work");
    c.memo.startWork = unhex(field(m, "start_work"), "simulator.start_work");
    const json& contacts = field(m, "contacts");
    if (!contacts.is_array()) throw CheckpointError("simulator.contacts: expected an array");
    for (std::size_t i = 0; i < contacts.size(); ++i) {
      const json& k = contacts[i];
      const std::string at = fmt::format("simulator.contacts[{}].", i);
      // A missing key is named with its record: simulator.contacts[i].KEY.
      auto field = [&](const json& rec, const char* key) -> const json& {
        if (!rec.is_object())
          throw CheckpointError(at.substr(0, at.size() - 1) + ": not an object");
        if (!rec.contains(key)) throw CheckpointError(at + key + ": missing");
        return rec.at(key);
      };
      Contact ct;
      ct.joint = smallInteger(field(k, "joint"), at + "joint", 0, INT_MAX);
      ct.side = smallInteger(field(k, "side"), at + "side", -1, 1);
      ct.tStart = unhex(field(k, "t_start"), (at + "t_start").c_str());
      ct.tEnd = unhex(field(k, "t_end"), (at + "t_end").c_str());
      ct.peakForce = unhex(field(k, "peak_force"), (at + "peak_force").c_str());
      ct.peakPenetration = unhex(field(k, "peak_penetration"), (at + "peak_penetration").c_str());
      ct.tPeak = unhex(field(k, "t_peak"), (at + "t_peak").c_str());
      ct.impulse = unhex(field(k, "impulse"), (at + "impulse").c_str());
      ct.step = integerValue(field(k, "step"), at + "step");
      ct.omega = unhex(field(k, "omega"), (at + "omega").c_str());
      c.memo.contacts.push_back(ct);
    }
    const json& open = field(m, "open");
    if (!open.is_array()) throw CheckpointError("simulator.open: expected an array");
    for (std::size_t i = 0; i < open.size(); ++i)
      c.memo.open.push_back(
          smallInteger(open[i], fmt::format("simulator.open[{}]", i), -1, INT_MAX));
    if (version >= 3) readAlpha(m, c.memo);
    const json& e = field(j, "energy_history");
    c.energyStride = integer(e, "stride");
    c.energyScale = unhex(field(e, "scale"), "energy_history.scale");
    const json& energy = field(e, "energy");
    const json& steps = field(e, "steps");
    if (!energy.is_array() || !steps.is_array())
      throw CheckpointError("energy_history: energy and steps must be arrays");
    for (std::size_t i = 0; i < energy.size(); ++i) {
      if (!energy[i].is_number())
        throw CheckpointError(fmt::format("energy_history.energy[{}]: expected a number", i));
      c.energy.push_back(energy[i].get<float>());
    }
    for (std::size_t i = 0; i < steps.size(); ++i)
      c.energySteps.push_back(integerValue(steps[i], fmt::format("energy_history.steps[{}]", i)));
    return c;
  } catch (const CheckpointError& e) {
    throw CheckpointError(path.string() + ": " + e.what());
  } catch (const json::exception& e) {
    throw CheckpointError(path.string() + ": not a readable checkpoint: " + e.what());
  }
}

namespace {

[[noreturn]] void bad(const std::string& field, const std::string& why) {
  throw CheckpointError(field + ": " + why);
}

void finiteIn(double x, const std::string& field, double lo, double hi) {
  if (!std::isfinite(x)) bad(field, fmt::format("{} is not a finite number", x));
  if (x < lo || x > hi) bad(field, fmt::format("{:.17g} is not in [{:g}, {:g}]", x, lo, hi));
}

void checkVector(const Eigen::VectorXd& v, const std::string& field, Eigen::Index n) {
  if (v.size() != n)
    bad(field, fmt::format("{} entries, the checkpoint's scene builds {} unknowns", v.size(), n));
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      bad(fmt::format("{}[{}]", field, i), fmt::format("{} is not a finite number", v[i]));
}

// t, step and the constant-step grid: step n ends at t_base + (n - step_base) dt, or earlier
// at a t_end it was cut to (a t_end since raised by `set`), never later.
void checkTime(const Checkpoint& c, const Simulator& sim, const SolverSpec& spec) {
  const State& s = c.state;
  const SimulatorMemo& m = c.memo;
  finiteIn(s.t, "state.t", 0.0, spec.tEnd);
  if (s.step < 0) bad("state.step", fmt::format("{} is negative", s.step));
  finiteIn(m.tBase, "simulator.t_base", 0.0, s.t);
  if (m.stepBase < 0 || m.stepBase > s.step)
    bad("simulator.step_base",
        fmt::format("{} is not in [0, state.step = {}]", m.stepBase, s.step));
  if (!(std::isfinite(m.h) && m.h > 0.0))
    bad("simulator.h", fmt::format("{} is not a positive step", m.h));
  // RK4 and generalized-alpha step on the constant grid (the adaptive pair does not).
  if (spec.integrator != SolverSpec::Integrator::DormandPrince54) {
    const double dt = sim.dt();
    const double grid = m.tBase + static_cast<double>(s.step - m.stepBase) * dt;
    // Or paused inside the next step at a stop event: t is then a contact's start, deepest
    // point or end exactly (Simulator::setEventVisitor).
    const bool onGrid = s.t <= grid + 1e-9 * dt && s.t > grid - dt;
    const bool atEvent = s.t > grid && s.t < grid + dt &&
                         std::any_of(m.contacts.begin(), m.contacts.end(), [&](const Contact& k) {
                           return k.tStart == s.t || k.tPeak == s.t || k.tEnd == s.t;
                         });
    if (!onGrid && !atEvent)
      bad("state.t",
          fmt::format("t = {:.17g} is not where step {} ends on the step grid "
                      "(simulator.t_base {:.17g} + (step - step_base {}) x dt {:g} = {:.17g}) "
                      "nor a contact event inside the step after it",
                      s.t, s.step, m.tBase, m.stepBase, dt, grid));
  }
  for (const auto& [v, name] : {std::pair{m.rejected, "simulator.rejected"},
                                {m.substeps, "simulator.substeps"},
                                {m.rhsEvaluations, "simulator.rhs_evaluations"}})
    if (v < 0) bad(name, fmt::format("{} is negative", v));
}

// Generalized-alpha's memory: an algorithmic acceleration of every coordinate (or none), of a
// state at or before t; Newton counts that are counts.
void checkAlpha(const Checkpoint& c, const Dynamics& dyn) {
  const SimulatorMemo& m = c.memo;
  if (m.alphaAcc.size() != 0) checkVector(m.alphaAcc, "simulator.alpha_acc", dyn.size());
  finiteIn(m.alphaT, "simulator.alpha_t", 0.0, c.state.t);
  // Where modified Newton's iteration matrix was assembled: a state of the run, a step > 0.
  if (m.alphaTangent.q.size() != 0) {
    checkVector(m.alphaTangent.q, "simulator.alpha_tangent_q", dyn.size());
    finiteIn(m.alphaTangent.h, "simulator.alpha_tangent_h", 1e-300,
             std::numeric_limits<double>::max());
  }
  const NewtonCounts& n = m.newton;
  for (const auto& [v, name] : {std::pair{n.steps, "simulator.newton.steps"},
                                {n.iterations, "simulator.newton.iterations"},
                                {n.residuals, "simulator.newton.residuals"},
                                {n.tangents, "simulator.newton.tangents"},
                                {n.factorizations, "simulator.newton.factorizations"},
                                {n.halvings, "simulator.newton.halvings"}})
    if (v < 0) bad(name, fmt::format("{} is negative", v));
}

// Each record of an engagement of a joint with an end stop, within the run; per joint at most
// one open record, the one simulator.open names.
void checkContacts(const SimulatorMemo& m, const Model& model, double t, long step) {
  const double huge = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    const Contact& k = m.contacts[i];
    const std::string at = fmt::format("simulator.contacts[{}].", i);
    if (k.joint < 0 || k.joint >= static_cast<int>(model.joints.size()))
      bad(at + "joint",
          fmt::format("{} is not a joint of the scene (it has {})", k.joint, model.joints.size()));
    if (!model.joints[static_cast<std::size_t>(k.joint)].stop)
      bad(at + "joint", fmt::format("joint '{}' has no end stop",
                                    model.joints[static_cast<std::size_t>(k.joint)].name));
    if (k.side != 1 && k.side != -1)
      bad(at + "side", fmt::format("{} is neither -1 nor +1", k.side));
    finiteIn(k.tStart, at + "t_start", 0.0, t);
    if (!(std::isfinite(k.tEnd) && (k.tEnd < 0.0 || (k.tEnd >= k.tStart && k.tEnd <= t))))
      bad(at + "t_end",
          fmt::format("{} is neither < 0 (still engaged) nor in [t_start, t]", k.tEnd));
    finiteIn(k.peakForce, at + "peak_force", 0.0, huge);
    finiteIn(k.peakPenetration, at + "peak_penetration", 0.0, huge);
    // Reached between the start and the end (or now, while engaged), or not yet (< 0).
    const double last = k.tEnd < 0.0 ? t : k.tEnd;
    if (!(std::isfinite(k.tPeak) && (k.tPeak < 0.0 || (k.tPeak >= k.tStart && k.tPeak <= last))))
      bad(at + "t_peak", fmt::format("{} is neither < 0 (not reached) nor in [t_start, {}]",
                                     k.tPeak, k.tEnd < 0.0 ? "t" : "t_end"));
    finiteIn(k.impulse, at + "impulse", 0.0, huge);
    // It began in a step taken so far, or in the one under way (a state paused at an event).
    if (k.step < 0 || k.step > step + 1)
      bad(at + "step", fmt::format("{} is not in [0, state.step + 1 = {}]", k.step, step + 1));
    finiteIn(k.omega, at + "omega", 0.0, huge);
  }
  if (m.open.size() != model.joints.size())
    bad("simulator.open",
        fmt::format("{} entries, the scene has {} joints", m.open.size(), model.joints.size()));
  std::vector<int> openOf(model.joints.size(), -1);
  for (std::size_t i = 0; i < m.contacts.size(); ++i)
    if (m.contacts[i].tEnd < 0.0) {
      const auto j = static_cast<std::size_t>(m.contacts[i].joint);
      if (openOf[j] >= 0)
        bad(fmt::format("simulator.contacts[{}].t_end", i), "a second open contact of its joint");
      openOf[j] = static_cast<int>(i);
    }
  for (std::size_t j = 0; j < m.open.size(); ++j)
    if (m.open[j] != openOf[j])
      bad(fmt::format("simulator.open[{}]", j),
          fmt::format("{} does not name joint '{}''s open contact ({})", m.open[j],
                      model.joints[j].name, openOf[j]));
}

// The sliders: a joint without an end stop holds only on its rail (the rule the step applies,
// engine/simulator.cpp offRail); one with stops is held by their spring, and the energy check
// below bounds how far it can have pressed into them.
void checkSliders(const State& s, const Model& model) {
  for (const Joint& j : model.joints) {
    if (j.stop) continue;
    const double L = model.beams[static_cast<std::size_t>(j.rail)].length;
    const double x = j.railX0 + s.q[j.xi];
    if (x < -1e-9 * L || x > L * (1.0 + 1e-9))
      bad(fmt::format("state.q[{}]", j.xi),
          fmt::format("joint '{}': the slider is at s = {:.17g}, off its rail '{}' [0, {:g}]",
                      j.name, x, model.beams[static_cast<std::size_t>(j.rail)].name, L));
  }
}

// The energy balance the step checks (engine/simulator.cpp, every kEnergyCheckSteps): after
// the start, E_kin + E_strain + E_stop - W_ext never grows by more than all the energy put in,
// the initial energy plus the largest |W_ext|. A state beyond it (a slider 1000 deep in its
// stop) is not one of this run.
void checkEnergy(const Checkpoint& c, const Dynamics& dyn) {
  const SimulatorMemo& m = c.memo;
  finiteIn(m.energy0, "simulator.energy0", -std::numeric_limits<double>::max(),
           std::numeric_limits<double>::max());
  finiteIn(m.maxWork, "simulator.max_work", 0.0, std::numeric_limits<double>::max());
  finiteIn(m.startWork, "simulator.start_work", -std::numeric_limits<double>::max(),
           std::numeric_limits<double>::max());
  if (!m.started) return;
  DynamicsWorkspace ws = dyn.workspace();
  const double work = c.state.work - m.startWork;
  double energy = dyn.mechanicalEnergy(c.state.q, c.state.qdot, ws), putIn = std::abs(work);
  if (dyn.hasGravity()) {  // a potential: in the energy, and its work is energy put in
    const double eg = dyn.gravityEnergyOf(ws.full);
    energy += eg;
    putIn += std::abs(eg);
  }
  const double created = energy - work - m.energy0;
  const double budget = m.energy0 + std::max(m.maxWork, putIn);
  // The slack: a state between two checks may be up to round-off above the balance.
  if (created > 0.0 &&
      !(created <= budget + 1e-6 * std::max(std::abs(budget), std::abs(m.energy0)))) {
    std::string where;
    const auto& joints = dyn.model().joints;
    for (std::size_t k = 0; k < joints.size(); ++k)
      if (joints[k].stop && dyn.stopSide(static_cast<int>(k), c.state.q) != 0)
        where += fmt::format(" (joint '{}' is in its end stop at xi = {:.6g})", joints[k].name,
                             c.state.q[joints[k].xi]);
    bad("state.q", fmt::format("the state's E_kin + E_strain + E_stop{} - W_ext exceeds the "
                               "start's by {:.6g}, more than all the energy put in ({:.6g}){}",
                               dyn.hasGravity() ? " + E_gravity" : "", created, budget, where));
  }
}

void checkEnergyHistory(const Checkpoint& c) {
  if (c.energyStride < 1)
    bad("energy_history.stride", fmt::format("{} is not at least 1", c.energyStride));
  finiteIn(c.energyScale, "energy_history.scale", 0.0, std::numeric_limits<double>::max());
  if (c.energy.size() != c.energySteps.size())
    bad("energy_history.steps",
        fmt::format("{} entries for {} energies", c.energySteps.size(), c.energy.size()));
  for (std::size_t i = 0; i < c.energy.size(); ++i) {
    if (!std::isfinite(c.energy[i]))
      bad(fmt::format("energy_history.energy[{}]", i),
          fmt::format("{} is not a finite number", c.energy[i]));
    const long k = c.energySteps[i];
    if (k < (i > 0 ? c.energySteps[i - 1] : 0) || k > c.state.step)
      bad(fmt::format("energy_history.steps[{}]", i),
          fmt::format("{} is not in [the previous step, state.step = {}]", k, c.state.step));
  }
}

}  // namespace

void checkCheckpoint(const Checkpoint& c, const Dynamics& dyn, const Simulator& sim) {
  const Model& model = dyn.model();
  checkVector(c.state.q, "state.q", dyn.size());
  checkVector(c.state.qdot, "state.qdot", dyn.size());
  if (!std::isfinite(c.state.work))
    bad("state.work", fmt::format("{} is not a finite number", c.state.work));
  checkTime(c, sim, model.solver);
  checkAlpha(c, dyn);
  checkContacts(c.memo, model, c.state.t, c.state.step);
  checkSliders(c.state, model);
  checkEnergy(c, dyn);
  checkEnergyHistory(c);
}

}  // namespace efgsim
