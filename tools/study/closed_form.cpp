#include "tools/study/closed_form.hpp"

#include <fmt/format.h>
#include <cmath>

namespace efgsim {
namespace {

ClosedForm notApplicable(const std::string& setting, const std::string& why) {
  ClosedForm c;
  c.setting = setting;
  c.why = why;
  return c;
}

bool near(double a, double b, double scale) {
  return std::abs(a - b) <= 1e-12 * scale;
}

std::string g(double x) {
  return fmt::format("{:.17g}", x);
}

// Everything of a scene that its solution depends on, other than the discretisation and the
// solver's numerical settings: key path -> value. Two scenes with equal data have the same
// exact solution.
std::map<std::string, std::string> physicalData(const ModelSpec& s) {
  std::map<std::string, std::string> d;
  const bool dynamic = s.solver.kind == SolverKind::Dynamic;
  d["solver.kind"] = dynamic ? "dynamic" : "static";
  if (dynamic) {
    d["solver.t_end"] = g(s.solver.tEnd);  // the window of rms metrics
    d["solver.joint_mass"] =
        s.solver.jointMass == SolverSpec::JointMass::Exact ? "exact" : "constant";
  } else {
    d["solver.linear"] = s.solver.linear ? "true" : "false";
  }
  d["beam"] = std::to_string(s.beams.size());
  for (const BeamSpec& b : s.beams) {
    const std::string k = "beam." + b.name + ".";
    d[k + "start"] = g(b.start.x()) + ", " + g(b.start.y());
    d[k + "end"] = g(b.end.x()) + ", " + g(b.end.y());
    d[k + "EA"] = g(b.section.EA);
    d[k + "GA"] = g(b.section.GA);
    d[k + "EI"] = g(b.section.EI);
    d[k + "rhoA"] = g(b.rhoA);
    d[k + "rhoI"] = g(b.rhoI);
  }
  d["support"] = std::to_string(s.supports.size());
  for (const SupportSpec& p : s.supports)
    d[p.key] =
        fmt::format("beam {}, at {}, fix {}{}{}", p.beam, g(p.at), p.fix[0], p.fix[1], p.fix[2]);
  d["load"] = std::to_string(s.loads.size());
  for (const LoadSpec& l : s.loads) {
    const LoadHistory& h = l.history;
    d[l.key] = fmt::format(
        "kind {}, beam {}, at {}, force {} {}, moment {}, q {} {}, m {}, history {} {} {} [{}] "
        "[{}]",
        static_cast<int>(l.kind), l.beam, g(l.at), g(l.force.x()), g(l.force.y()), g(l.moment),
        g(l.q.x()), g(l.q.y()), g(l.m), static_cast<int>(h.kind), g(h.start), g(h.end),
        fmt::join(h.t, " "), fmt::join(h.f, " "));
  }
  d["joint"] = std::to_string(s.joints.size());
  for (const JointSpec& j : s.joints)
    d[j.key] = fmt::format("slider {} at {}, rail {}, alpha {} {}, stop {} {} {}", j.slider,
                           g(j.sliderAt), j.rail, j.hasAlpha, g(j.alpha), j.stop.enabled,
                           g(j.stop.stiffness), g(j.stop.gap));
  return d;
}

ClosedForm literalValues(const Scene& scene, const Scene& file) {
  const auto here = physicalData(scene.spec), there = physicalData(file.spec);
  for (const auto& [key, value] : here) {
    const auto it = there.find(key);
    if (it == there.end())
      return notApplicable(
          key, fmt::format("{} is not in {}, whose data the [reference] values are for", key,
                           file.file));
    if (it->second != value)
      return notApplicable(
          key, fmt::format("{} is {} here and {} in {}, whose data the [reference] values are for",
                           key, value, it->second, file.file));
  }
  for (const auto& [key, value] : there)
    if (!here.count(key))
      return notApplicable(key, fmt::format("{} of {} is missing here", key, file.file));
  ClosedForm c;
  c.values = scene.reference;
  c.source = scene.referenceSource.empty() ? std::string("[reference] in ") + file.file
                                           : scene.referenceSource;
  return c;
}

}  // namespace

ClosedForm timoshenkoCantilever(const ModelSpec& s) {
  if (s.solver.kind != SolverKind::Static)
    return notApplicable("solver.kind", "solver.kind is dynamic: the closed form is static");
  if (!s.solver.linear)
    return notApplicable(
        "solver.linear",
        "solver.linear is false: the closed form is that of the linear (small-displacement) beam");
  if (s.beams.size() != 1)
    return notApplicable("beam",
                         fmt::format("{} beams: the closed form is for one", s.beams.size()));
  if (!s.joints.empty())
    return notApplicable("joint", "a joint: the closed form is for a single beam");
  const BeamSpec& b = s.beams[0];
  const Eigen::Vector2d axis = b.end - b.start;
  const double L = axis.norm();
  const Eigen::Vector2d e = axis / L, n(-e.y(), e.x());
  if (s.supports.size() != 1)
    return notApplicable(
        "support", fmt::format("{} supports: the closed form is for one clamp", s.supports.size()));
  const SupportSpec& c = s.supports[0];
  if (c.at != 0.0)
    return notApplicable(
        c.key + ".at",
        c.key + " is not at the start: the closed form is for a beam clamped at its start");
  if (!(c.fix[0] && c.fix[1] && c.fix[2]))
    return notApplicable(c.key + ".fix",
                         c.key + " does not fix u, v and phi: the closed form is for a clamp");
  double p = 0, qa = 0, P = 0, Fa = 0, M = 0;
  for (const LoadSpec& l : s.loads) {
    if (l.kind == LoadSpec::Kind::Distributed) {
      if (l.m != 0.0)
        return notApplicable(l.key + ".m",
                             l.key + " is a distributed moment: the closed form has none");
      p += l.q.dot(n), qa += l.q.dot(e);
    } else {
      if (!near(l.at, L, L))
        return notApplicable(l.key + ".at",
                             l.key + " is not at the free end: the closed form has end loads only");
      P += l.force.dot(n), Fa += l.force.dot(e), M += l.moment;
    }
  }
  const double EI = b.section.EI, GA = b.section.GA, EA = b.section.EA;
  const double phi = (p * L * L * L / 6 + P * L * L / 2 + M * L) / EI;
  const double v = (p * L * L * L * L / 8 + P * L * L * L / 3 + M * L * L / 2) / EI +
                   (p * L * L / 2 + P * L) / GA;
  const double ua = (qa * L * L / 2 + Fa * L) / EA;
  const Eigen::Vector2d tip = ua * e + v * n;
  ClosedForm r;
  r.values[b.name + ".end.u"] = tip.x();
  r.values[b.name + ".end.v"] = tip.y();
  r.values[b.name + ".end.phi"] = phi;
  r.source =
      "the linear Timoshenko cantilever from each case's own L, EI, GA_s, EA and loads: phi(L) = "
      "(pL^3/6 + "
      "PL^2/2 + ML)/EI, v(L) = (pL^4/8 + PL^3/3 + ML^2/2)/EI + (pL^2/2 + PL)/GA_s, u(L) = (q_a "
      "L^2/2 + F_a L)/EA";
  return r;
}

ClosedForm eulerBernoulliCantilever(const ModelSpec& s) {
  ModelSpec rigid = s;
  for (BeamSpec& b : rigid.beams) b.section.GA = INFINITY;  // (pL^2/2 + PL)/GA_s = 0
  ClosedForm r = timoshenkoCantilever(rigid);
  if (r.applies())
    r.source =
        "the linear Euler-Bernoulli cantilever (no shear deformation) from each case's own L, EI, "
        "EA and loads: phi(L) = (pL^3/6 + PL^2/2 + ML)/EI, v(L) = (pL^4/8 + PL^3/3 + ML^2/2)/EI, "
        "u(L) = (q_a L^2/2 + F_a L)/EA";
  return r;
}

ClosedForm closedFormOf(const Scene& scene, const Scene& file) {
  if (scene.referenceClosedForm == "timoshenko_cantilever") return timoshenkoCantilever(scene.spec);
  if (scene.referenceClosedForm == "euler_bernoulli_cantilever")
    return eulerBernoulliCantilever(scene.spec);
  if (!scene.referenceClosedForm.empty())
    return notApplicable("reference.closed_form",
                         "unknown closed form " + scene.referenceClosedForm);
  if (scene.reference.empty())
    return notApplicable("reference", scene.file + " has no [reference]");
  return literalValues(scene, file);
}

ClosedReference closedReference(const StudyPlan& plan, const std::vector<Metric>& metrics) {
  ClosedReference r;
  const std::string text = readSceneText(plan.scene);
  const Scene file = parseScene(text, plan.scene);  // the data literal [reference] values are for
  if (file.referenceClosedForm.empty() && file.reference.empty()) {
    r.why = plan.scene + " has no [reference]";
    return r;
  }
  r.inScene = true;
  for (long k = 0; k < plan.caseCount() && r.applies(); ++k) {
    const ClosedForm c = closedFormOf(parseScene(text, plan.scene, plan.caseSets(k)), file);
    const std::string which = fmt::format("case {} ({})", k, fmt::join(plan.caseValues(k), ", "));
    if (!c.applies()) r.why = fmt::format("{}: {}", which, c.why);
    std::vector<double> v;
    for (std::size_t m = 0; m < metrics.size() && r.applies(); ++m) {
      const auto it = c.values.find(metrics[m].text);
      if (metrics[m].kind == Metric::Kind::Rms || it == c.values.end()) {
        std::string has;
        for (const auto& [name, value] : c.values) has.append(has.empty() ? "" : ", ").append(name);
        r.why = fmt::format("it has no value for {} (only for {})", metrics[m].text, has);
      } else {
        v.push_back(it->second);
      }
    }
    r.values.push_back(std::move(v));
    r.source = c.source;
  }
  if (!r.applies()) r.values.clear();
  return r;
}

InputError closedRefused(const ClosedReference& r) {
  return InputError("--reference closed", "", "the scene's closed form does not apply: " + r.why);
}

}  // namespace efgsim
