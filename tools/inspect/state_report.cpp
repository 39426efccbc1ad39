#include "tools/inspect/state_report.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/observables.hpp"

namespace efgsim {
namespace {

double drift(const Observables& ob, double scale) {
  const double sc = std::max({scale, std::abs(ob.work), ob.mechanical(), std::abs(ob.gravity)});
  return sc > 0.0 ? ob.total() / sc : 0.0;
}

const char* sideName(int side) {
  return side > 0 ? "end" : side < 0 ? "start" : "free";
}

// Joint k's contact at the state: "engaging" at the first instant of its open contact (a
// state paused at the engagement: clearance 0, the stop force 0), "releasing" at the last
// instant of one (tEnd == t), else the side as `side(stopSide)` names it.
std::string contactOf(const InspectSession& session, int k, const char* (*side)(int)) {
  const Simulator& sim = session.simulator();
  const State& s = session.state();
  const auto& contacts = sim.contacts();
  const int open = sim.openContact(k);
  if (open >= 0 && contacts[static_cast<std::size_t>(open)].tStart == s.t) return "engaging";
  // The joint's last contact: the one that can have ended now.
  const auto last = std::find_if(contacts.rbegin(), contacts.rend(),
                                 [k](const Contact& c) { return c.joint == k; });
  if (last != contacts.rend() && last->tEnd == s.t) return "releasing";
  return side(session.dynamics().stopSide(k, s.q));
}

std::string optionalTime(double t, const char* none) {
  return t < 0.0 ? std::string(none) : fmt::format("{:.9f}", t);
}

}  // namespace

std::string stateTable(const InspectSession& session) {
  const Dynamics& dyn = session.dynamics();
  const State& s = session.state();
  const Model& m = session.model();
  const Observables ob = observe(dyn, s);
  std::string out;
  auto row = [&out](const std::string& name, const std::string& value) {
    out += fmt::format("  {:<22} {}\n", name, value);
  };
  row("t", fmt::format("{:.10g}  (t_end {:g})", s.t, m.solver.tEnd));
  row("step", fmt::format("{}", s.step));
  row("E_kin", fmt::format("{:.10g}", ob.kinetic));
  row("E_strain", fmt::format("{:.10g}", ob.elastic()));
  row("E_stop", fmt::format("{:.10g}", ob.stop));
  if (m.hasGravity) row("E_gravity", fmt::format("{:.10g}", ob.gravity));
  row("W_ext", fmt::format("{:.10g}", ob.work));
  row("E_total", fmt::format("{:.10g}  (E_kin + E_strain + E_stop{} - W_ext)", ob.total(),
                             m.hasGravity ? " + E_gravity" : ""));
  row("drift",
      fmt::format("{:.3e}  (E_total / largest energy so far)", drift(ob, session.track().scale())));
  for (std::size_t k = 0; k < ob.joints.size(); ++k) {
    const auto& j = ob.joints[k];
    const std::string p = "joint " + m.joints[k].name + ".";
    row(p + "xi", fmt::format("{:.10g}", j.xi));
    row(p + "xi_dot", fmt::format("{:.10g}", j.xiDot));
    row(p + "residual", fmt::format("{:.3e}", j.residual));
    row(p + "stop_force", fmt::format("{:.10g}", j.stopForce));
    row(p + "contact", contactOf(session, static_cast<int>(k), contactText));
  }
  for (std::size_t i = 0; i < ob.beams.size(); ++i) {
    const auto& b = ob.beams[i];
    const std::string p = "beam " + m.beams[i].name + ".";
    row(p + "start",
        fmt::format("x {:.8g}, y {:.8g}, phi {:.8g}", b.start[0], b.start[1], b.start[2]));
    row(p + "end", fmt::format("x {:.8g}, y {:.8g}, phi {:.8g}", b.end[0], b.end[1], b.end[2]));
  }
  const auto& contacts = session.simulator().contacts();
  row("contacts", fmt::format("{}", contacts.size()));
  for (std::size_t c = contacts.size() > 5 ? contacts.size() - 5 : 0; c < contacts.size(); ++c) {
    const Contact& k = contacts[c];
    row(fmt::format("  contact {}", c + 1),
        fmt::format("joint {} at the rail's {}, t = {:.9f} .. {}, peak force {:.5g} at t = {} "
                    "(penetration {:.5g}), impulse {:.5g}{}",
                    m.joints[static_cast<std::size_t>(k.joint)].name, k.side > 0 ? "end" : "start",
                    k.tStart, optionalTime(k.tEnd, "(engaged)"), k.peakForce,
                    optionalTime(k.tPeak, "(not yet)"), k.peakPenetration, k.impulse,
                    k.tEnd < 0.0 ? " so far" : ""));
  }
  return out;
}

std::string stateJson(const InspectSession& session) {
  using json = nlohmann::ordered_json;  // keys in the order written: t first
  const Dynamics& dyn = session.dynamics();
  const State& s = session.state();
  const Model& m = session.model();
  const Observables ob = observe(dyn, s);
  json j;
  j["t"] = s.t;
  j["step"] = s.step;
  j["E_kin"] = ob.kinetic;
  j["E_strain"] = ob.elastic();
  j["E_stop"] = ob.stop;
  if (m.hasGravity) j["E_gravity"] = ob.gravity;
  j["W_ext"] = ob.work;
  j["E_total"] = ob.total();
  j["drift"] = drift(ob, session.track().scale());
  j["joints"] = json::array();
  for (std::size_t k = 0; k < ob.joints.size(); ++k) {
    const auto& o = ob.joints[k];
    j["joints"].push_back({{"name", m.joints[k].name},
                           {"xi", o.xi},
                           {"xi_dot", o.xiDot},
                           {"residual", o.residual},
                           {"stop_force", o.stopForce},
                           {"contact", contactOf(session, static_cast<int>(k), sideName)}});
  }
  j["beams"] = json::array();
  for (std::size_t i = 0; i < ob.beams.size(); ++i) {
    const auto& b = ob.beams[i];
    j["beams"].push_back({{"name", m.beams[i].name},
                          {"start", {b.start[0], b.start[1], b.start[2]}},
                          {"end", {b.end[0], b.end[1], b.end[2]}},
                          {"centre_of_mass", {b.centreOfMass[0], b.centreOfMass[1]}}});
  }
  j["contacts"] = json::array();
  for (const Contact& k : session.simulator().contacts())
    j["contacts"].push_back({{"joint", m.joints[static_cast<std::size_t>(k.joint)].name},
                             {"side", k.side > 0 ? "end" : "start"},
                             {"t_start", k.tStart},
                             {"t_end", k.tEnd < 0.0 ? json(nullptr) : json(k.tEnd)},
                             {"peak_force", k.peakForce},
                             {"peak_penetration", k.peakPenetration},
                             {"t_peak", k.tPeak < 0.0 ? json(nullptr) : json(k.tPeak)},
                             {"impulse", k.impulse},
                             {"step", k.step},
                             {"omega", k.omega}});
  // nlohmann writes doubles in the shortest form that reads back to the same bits.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace efgsim
