#include "tools/scene/scene_loader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <tuple>

#include "engine/number_text.hpp"
#include "tools/scene/set_override.hpp"
#include "tools/scene/toml_guard.hpp"

namespace efgsim {
namespace {

// Regular subdivision of [0, L] into `count` points.
std::vector<double> regular(long long count, double L) {
  std::vector<double> x(static_cast<std::size_t>(count));
  for (long long i = 0; i < count; ++i)
    x[i] = L * static_cast<double>(i) / static_cast<double>(count - 1);
  x.back() = L;
  return x;
}

// `nodes` or `cells`: an integer count (regular) or an explicit list of coordinates.
std::vector<double> countOrList(TableReader& r, std::string_view key, long long countOffset,
                                long long maxCount, double L, std::vector<double> def) {
  const toml::node* n = r.get(key);
  if (!n) return def;
  if (n->is_integer()) {
    const long long c = r.integer(key, 2 - countOffset, maxCount);
    return regular(c + countOffset, L);
  }
  if (n->is_array()) {
    const auto* a = n->as_array();
    if (a->size() > static_cast<std::size_t>(maxCount + countOffset))
      r.fail(key, "too many entries (at most " + std::to_string(maxCount + countOffset) + ")");
    return r.numberList(key);
  }
  r.fail(key, "expected an integer count or an array of coordinates, got " + tomlTypeName(*n));
}

// `at`: "start", "end" or a material coordinate in [0, L].
double readAt(TableReader& r, double L) {
  const toml::node* n = r.get("at");
  if (!n) r.fail("at", "required key 'at' is missing (\"start\", \"end\" or a coordinate)");
  if (auto s = n->as_string()) {
    if (s->get() == "start") return 0.0;
    if (s->get() == "end") return L;
    r.fail("at", "\"" + s->get() + "\" is not \"start\", \"end\" or a material coordinate");
  }
  const double x = r.number("at");
  if (!(x >= 0.0 && x <= L))
    r.fail("at", "material coordinate " + roundTrip(x) + " lies outside the beam [0, " +
                     roundTrip(L) + "]");
  return x;
}

// The entries of an array of tables such as [[beam]].
std::vector<std::pair<const toml::table*, std::string>> entries(TableReader& root,
                                                                std::string_view key) {
  std::vector<std::pair<const toml::table*, std::string>> out;
  const toml::array* a = root.array(key);
  if (!a) return out;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::table* t = a->get(i)->as_table();
    if (!t)
      root.failAt(a->get(i), root.keyPath(key),
                  "entry " + std::to_string(i) + " must be a table ([[" + std::string(key) + "]])");
    // Names address entries in --set paths and outputs: unique, and not a bare index.
    if (const auto* n = t->get_as<std::string>("name"); n && !n->get().empty()) {
      const std::string& nm = n->get();
      const std::string kp = std::string(key) + "." + std::to_string(i) + ".name";
      if (nm.find_first_not_of("0123456789") == std::string::npos)
        root.failAt(n, kp, "a name must not be a number (it would hide an index in --set paths)");
      if (std::find(names.begin(), names.end(), nm) != names.end())
        root.failAt(n, kp, "another [[" + std::string(key) + "]] is named '" + nm + "'");
      names.push_back(nm);
    }
    out.emplace_back(t, std::string(key) + "." + entryName(*t, i));
    root.note(out.back().second, *t);
  }
  return out;
}

// A required `name` that prefixes history.csv columns ("<name>.reaction"): non-empty, without
// dots, spaces or quotes; `what` names the entry kind in the error.
std::string columnName(TableReader& r, const std::string& what) {
  std::string name = r.string("name");
  if (name.empty() || name.find_first_of(". \t\"'") != std::string::npos)
    r.fail("name", "a " + what + " name must be non-empty, without dots, spaces or quotes");
  return name;
}

int findBeam(TableReader& r, const ModelSpec& spec) {
  const std::string name = r.string("beam");
  for (std::size_t i = 0; i < spec.beams.size(); ++i)
    if (spec.beams[i].name == name) return static_cast<int>(i);
  std::string names;
  for (const auto& b : spec.beams) names += (names.empty() ? "'" : ", '") + b.name + "'";
  r.fail("beam", "no beam named '" + name + "' (beams: " + names + ")");
}

double beamLength(const BeamSpec& b) {
  return std::hypot(b.end.x() - b.start.x(), b.end.y() - b.start.y());
}

struct Loader {
  Scene& scene;

  void solver(TableReader& root) {
    SolverSpec& s = scene.spec.solver;
    const toml::table* t = root.table("solver");
    if (!t) return;
    TableReader r(*t, "solver", scene.ctx);
    s.kind = r.choice("kind", {"static", "dynamic"}, "static") == "static" ? SolverKind::Static
                                                                           : SolverKind::Dynamic;
    s.linear = r.boolean("linear", false);
    s.loadSteps = static_cast<int>(r.integer("load_steps", 1, 100000, 10));
    s.maxIterations = static_cast<int>(r.integer("max_iterations", 1, 10000, 30));
    s.tolerance = r.number("tolerance", 1e-9);
    if (!(s.tolerance > 0.0 && s.tolerance <= 1e-2)) r.fail("tolerance", "must be in (0, 1e-2]");
    // dt: a positive step, or "auto" (a fraction of the stability limit at t = 0, taken when
    // the run starts; docs/stability.md).
    const toml::node* dt = r.get("dt");
    if (dt && dt->is_string()) {
      if (dt->as_string()->get() != "auto")
        r.fail("dt",
               "expected a positive time step or \"auto\", got \"" + dt->as_string()->get() + "\"");
      s.autoDt = true;
    } else {
      s.dt = r.number("dt", 1e-3);
      if (!(s.dt > 0.0)) r.fail("dt", "time step must be positive (or \"auto\")");
    }
    s.tEnd = r.number("t_end", 1.0);
    if (!(s.tEnd > 0.0)) r.fail("t_end", "end time must be positive");
    if (!s.autoDt && s.tEnd / s.dt > 1e10) r.fail("dt", "more than 1e10 steps to t_end");
    const std::string integrator =
        r.choice("integrator", {"rk4", "dopri5", "generalized_alpha"}, "rk4");
    s.integrator = integrator == "rk4"      ? SolverSpec::Integrator::Rk4
                   : integrator == "dopri5" ? SolverSpec::Integrator::DormandPrince54
                                            : SolverSpec::Integrator::GeneralizedAlpha;
    s.rhoInf = r.number("rho_inf", 0.9);
    if (!(s.rhoInf >= 0.0 && s.rhoInf <= 1.0)) r.fail("rho_inf", "must be in [0, 1]");
    s.newtonUpdate = r.choice("newton", {"modified", "full"}, "modified") == "full"
                         ? SolverSpec::NewtonUpdate::Full
                         : SolverSpec::NewtonUpdate::Modified;
    s.stepHalvings = static_cast<int>(r.integer("step_halvings", 0, 30, 6));
    s.rtol = r.number("rtol", 1e-6);
    if (!(s.rtol > 0.0 && s.rtol <= 0.1)) r.fail("rtol", "must be in (0, 0.1]");
    s.atol = r.number("atol", 1e-9);
    if (!(s.atol > 0.0)) r.fail("atol", "must be positive");
    s.jointMass = r.choice("joint_mass", {"exact", "constant"}, "exact") == "exact"
                      ? SolverSpec::JointMass::Exact
                      : SolverSpec::JointMass::Constant;
    s.stopIntegration =
        r.choice("end_stop_integration", {"substeps", "impulse"}, "substeps") == "impulse"
            ? SolverSpec::StopIntegration::Impulse
            : SolverSpec::StopIntegration::Substeps;
    s.outputDt = r.number("output_dt", 0.0);
    if (s.outputDt < 0.0) r.fail("output_dt", "must not be negative");
    r.finish();
  }

  void discretization(TableReader& beam, BeamSpec& b) {
    const double L = beamLength(b);
    DiscretizationSpec& d = b.disc;
    const toml::table* t = beam.table("discretization");
    static const toml::table empty;
    TableReader r(t ? *t : empty, beam.keyPath("discretization"), scene.ctx);
    d.method =
        r.choice("method", {"efg", "fem"}, "efg") == "efg" ? ShapeMethod::Efg : ShapeMethod::Fem;
    d.nodes = countOrList(r, "nodes", 0, kMaxNodesPerBeam, L, regular(11, L));
    const long long defaultCells = static_cast<long long>(d.nodes.size()) - 1;
    d.cells = countOrList(r, "cells", 1, kMaxCellsPerBeam, L, regular(defaultCells + 1, L));
    // FEM integrates element by element over its nodes; `cells` is for EFG background cells.
    if (d.method == ShapeMethod::Fem) d.cells.clear();
    double h = 0.0;
    for (std::size_t i = 1; i < d.nodes.size(); ++i) h = std::max(h, d.nodes[i] - d.nodes[i - 1]);
    // support = R (a length), or "Fh": F times the largest node spacing, so that a study over
    // node counts keeps r/h fixed.
    const toml::node* sn = r.get("support");
    if (sn && sn->is_string()) {
      const std::string text = sn->as_string()->get();
      char* end = nullptr;
      const double f = std::strtod(text.c_str(), &end);
      if (text.size() < 2 || end != text.c_str() + text.size() - 1 || text.back() != 'h' ||
          !std::isfinite(f) || !(f > 0.0))
        r.fail("support",
               "expected a length, or \"Fh\" (F times the node spacing, e.g. \"2.5h\"), got \"" +
                   text + "\"");
      d.support = f * h;
    } else {
      d.support = r.number("support", 2.5 * h);
    }
    d.gauss = static_cast<int>(r.integer("gauss", 1, 7, 3));
    d.reducedGauss =
        r.has("reduced_gauss") ? static_cast<int>(r.integer("reduced_gauss", 1, 7)) : 0;
    const std::string bm =
        r.choice("boundary", {"modified", "penalty", "lagrange"}, std::string("modified"));
    d.boundary = bm == "modified"  ? BoundaryMethod::Modified
                 : bm == "penalty" ? BoundaryMethod::Penalty
                                   : BoundaryMethod::Lagrange;
    d.penalty = r.number("penalty", 0.0);
    if (r.has("penalty") && !(d.penalty > 0.0)) r.fail("penalty", "must be positive");
    r.finish();
  }

  void beams(TableReader& root) {
    for (auto [t, key] : entries(root, "beam")) {
      TableReader r(*t, key, scene.ctx);
      BeamSpec b;
      b.name = r.string("name");
      if (b.name.empty() || b.name.find_first_of(". \t\"'") != std::string::npos)
        r.fail("name", "a beam name must be non-empty, without dots, spaces or quotes");
      // Distinct names: entries() above. Lengths, rigidities and densities are checked by
      // the engine (buildBeam), whose ModelError buildModel() locates at the key.
      const auto s = r.numbers("start", 2), e = r.numbers("end", 2);
      b.start = {s[0], s[1]};
      b.end = {e[0], e[1]};
      b.section.EA = r.number("EA");
      b.section.GA = r.number("GA");
      b.section.EI = r.number("EI");
      b.rhoA = r.number("rhoA", 0.0);
      b.rhoI = r.number("rhoI", 0.0);
      discretization(r, b);
      r.finish();
      scene.spec.beams.push_back(std::move(b));
    }
    if (scene.spec.beams.empty()) root.fail("beam", "a scene needs at least one [[beam]]");
  }

  void supports(TableReader& root) {
    for (auto [t, key] : entries(root, "support")) {
      TableReader r(*t, key, scene.ctx);
      SupportSpec s;
      s.key = key;
      s.name = r.string("name", "");  // a named support's reaction is in history.csv
      s.beam = findBeam(r, scene.spec);
      s.at = readAt(r, beamLength(scene.spec.beams[s.beam]));
      if (r.has("slide")) {  // a roller: the point moves only along this direction
        const auto c = r.numbers("slide", 2);
        s.hasSlide = true;
        s.slide = {c[0], c[1]};
        if (!s.slide.allFinite() || !(s.slide.norm() > 0.0))
          r.fail("slide", "the direction must be a finite, non-zero vector");
      }
      const toml::array* fix = r.array("fix");
      if (!fix && !s.hasSlide)
        r.fail("fix", "required key 'fix' is missing (a list of \"u\", \"v\", \"phi\")");
      if (fix && fix->empty()) r.fail("fix", "fixes nothing: give some of \"u\", \"v\", \"phi\"");
      for (std::size_t i = 0; fix && i < fix->size(); ++i) {
        const auto* str = fix->get(i)->as_string();
        const std::string v = str ? str->get() : "";
        const int c = v == "u" ? 0 : v == "v" ? 1 : v == "phi" ? 2 : -1;
        if (c < 0)
          r.failAt(fix->get(i), r.keyPath("fix"),
                   "entry " + std::to_string(i) + " must be \"u\", \"v\" or \"phi\"");
        if (s.fix[c]) r.failAt(fix->get(i), r.keyPath("fix"), "\"" + v + "\" is fixed twice");
        if (s.hasSlide && c < 2)
          r.failAt(fix->get(i), r.keyPath("fix"),
                   "a roller (slide) already constrains u and v; fix may only add \"phi\"");
        s.fix[c] = true;
      }
      r.finish();
      scene.spec.supports.push_back(s);
    }
  }

  void history(const toml::table& t, const std::string& key, LoadHistory& h) {
    TableReader r(t, key, scene.ctx);
    const std::string kind = r.choice("kind", {"constant", "pulse", "table"});
    if (kind == "constant") {
      h.kind = LoadHistory::Kind::Constant;
    } else if (kind == "pulse") {
      h.kind = LoadHistory::Kind::Pulse;
      h.start = r.number("start", 0.0);
      h.end = r.number("end");
      if (!(h.end > h.start)) r.fail("end", "the pulse must end after it starts");
    } else {
      h.kind = LoadHistory::Kind::Table;
      h.t = r.numberList("t");
      h.f = r.numberList("factor");
      if (h.f.size() != h.t.size())
        r.fail("factor", "needs as many entries as t (" + std::to_string(h.t.size()) + ")");
      for (std::size_t i = 1; i < h.t.size(); ++i)
        if (!(h.t[i] > h.t[i - 1])) r.fail("t", "times must be strictly increasing");
    }
    r.finish();
  }

  int beamByName(TableReader& r, std::string_view key) {
    const std::string name = r.string(key);
    for (std::size_t i = 0; i < scene.spec.beams.size(); ++i)
      if (scene.spec.beams[i].name == name) return static_cast<int>(i);
    r.fail(key, "no beam named '" + name + "'");
  }

  void joints(TableReader& root) {
    for (auto [t, key] : entries(root, "joint")) {
      TableReader r(*t, key, scene.ctx);
      JointSpec j;
      j.key = key;
      j.name = r.string("name");
      if (j.name.empty() || j.name.find_first_of(". \t\"'") != std::string::npos)
        r.fail("name", "a joint name must be non-empty, without dots, spaces or quotes");
      const std::string kind = r.choice("kind", {"translational", "revolute", "rigid"});
      if (kind != "translational") {
        pin(r, key, j.name, kind);
        continue;
      }
      const toml::table* sl = r.table("slider");
      if (!sl)
        r.fail("slider", "required key 'slider' is missing, e.g. { beam = \"M\", at = \"end\" }");
      TableReader sr(*sl, r.keyPath("slider"), scene.ctx);
      j.slider = beamByName(sr, "beam");
      j.sliderAt = readAt(sr, beamLength(scene.spec.beams[j.slider]));
      sr.finish();
      j.rail = beamByName(r, "rail");
      if (r.has("alpha")) {
        j.hasAlpha = true;
        j.alpha = r.number("alpha");
      }
      if (const toml::table* st = r.table("end_stop")) {
        TableReader er(*st, r.keyPath("end_stop"), scene.ctx);
        j.stop.enabled = er.boolean("enabled", true);
        j.stop.stiffness = er.number("stiffness", 1e9);
        if (!(j.stop.stiffness > 0.0)) er.fail("stiffness", "must be positive");
        j.stop.gap = er.number("gap", 0.0);
        if (er.has("gap") && !(j.stop.gap > 0.0)) er.fail("gap", "must be positive");
        er.finish();
      }
      r.finish();
      scene.spec.joints.push_back(j);
    }
  }

  // A revolute or rigid joint: a = { beam, at }, b = { beam, at } (engine/pin_joint.hpp).
  void pin(TableReader& r, const std::string& key, const std::string& name,
           const std::string& kind) {
    PinSpec p;
    p.key = key;
    p.name = name;
    p.kind = kind == "rigid" ? PinSpec::Kind::Rigid : PinSpec::Kind::Revolute;
    for (auto [side, beam, at] :
         {std::tuple{"a", &p.beamA, &p.atA}, std::tuple{"b", &p.beamB, &p.atB}}) {
      const toml::table* t = r.table(side);
      if (!t)
        r.fail(side, std::string("required key '") + side +
                         "' is missing, e.g. { beam = \"crank\", at = \"end\" }");
      TableReader pr(*t, r.keyPath(side), scene.ctx);
      *beam = beamByName(pr, "beam");
      *at = readAt(pr, beamLength(scene.spec.beams[*beam]));
      pr.finish();
    }
    r.finish();
    scene.spec.pins.push_back(p);
  }

  // [[mass]]: a rigid point mass on a beam; m, J and where it may sit are checked by the
  // engine (engine/point_mass.cpp), whose ModelError buildModel() locates at the key.
  void masses(TableReader& root) {
    for (auto [t, key] : entries(root, "mass")) {
      TableReader r(*t, key, scene.ctx);
      MassSpec ms;
      ms.key = key;
      ms.name = columnName(r, "mass");
      ms.beam = findBeam(r, scene.spec);
      ms.at = readAt(r, beamLength(scene.spec.beams[ms.beam]));
      ms.m = r.number("m");
      ms.J = r.number("J", 0.0);
      r.finish();
      scene.spec.masses.push_back(ms);
    }
  }

  // [[drive]]: one component of a beam point prescribed in time (engine/drive.hpp), either
  // rate (+ ramp_time) or table = { t = [...], value = [...] }. The profile and the point are
  // checked by the engine (engine/drive.cpp, drive_profile.cpp), located at the key.
  void drives(TableReader& root) {
    for (auto [t, key] : entries(root, "drive")) {
      TableReader r(*t, key, scene.ctx);
      DriveSpec d;
      d.key = key;
      d.name = columnName(r, "drive");
      d.beam = findBeam(r, scene.spec);
      d.at = readAt(r, beamLength(scene.spec.beams[d.beam]));
      const std::string c = r.choice("component", {"u", "v", "phi"});
      d.component = c == "u" ? 0 : c == "v" ? 1 : 2;
      if (r.has("table")) {
        if (r.has("rate")) r.fail("rate", "give either rate (with ramp_time) or table, not both");
        if (r.has("ramp_time")) r.fail("ramp_time", "ramp_time belongs to rate, not to a table");
        const toml::table* tt = r.table("table");
        if (!tt) r.fail("table", "expected a table { t = [...], value = [...] }");
        TableReader tr(*tt, r.keyPath("table"), scene.ctx);
        d.hasTable = true;
        d.tableT = tr.numberList("t");
        d.tableValue = tr.numberList("value");
        tr.finish();
      } else {
        d.rate = r.number("rate");
        d.rampTime = r.number("ramp_time", 0.0);
        if (!(d.rampTime >= 0.0)) r.fail("ramp_time", "must be >= 0 (0: the rate from t = 0)");
      }
      r.finish();
      scene.spec.drives.push_back(d);
    }
  }

  // [initial]: a rigid motion of the whole scene at t = 0 (engine/initial_motion.hpp), which
  // the engine checks against the constraints, or the static start (engine/static_start.hpp).
  void initial(TableReader& root) {
    const toml::table* t = root.table("initial");
    if (!t) return;
    TableReader r(*t, "initial", scene.ctx);
    InitialSpec& in = scene.spec.initial;
    in.given = true;
    if (r.has("velocity")) {
      const auto v = r.numbers("velocity", 2);
      in.velocity = {v[0], v[1]};
    }
    in.angularVelocity = r.number("angular_velocity", 0.0);
    if (r.has("about")) {
      const auto a = r.numbers("about", 2);
      in.about = {a[0], a[1]};
    }
    if (!in.velocity.allFinite() || !std::isfinite(in.angularVelocity) || !in.about.allFinite())
      r.fail(r.has("velocity") ? "velocity" : "angular_velocity", "must be finite");
    in.isStatic = r.boolean("static", false);
    if (scene.spec.solver.kind != SolverKind::Dynamic)
      r.fail("velocity", "an initial motion needs solver.kind = \"dynamic\"");
    r.finish();
  }

  // gravity = [gx, gy] [length/time^2]: none unless given.
  void gravity(TableReader& root) {
    if (!root.has("gravity")) return;
    const auto g = root.numbers("gravity", 2);
    scene.spec.hasGravity = true;
    scene.spec.gravity = {g[0], g[1]};
  }

  void loads(TableReader& root) {
    for (auto [t, key] : entries(root, "load")) {
      TableReader r(*t, key, scene.ctx);
      LoadSpec l;
      l.key = key;
      r.string("name", "");
      l.kind = r.choice("kind", {"point", "distributed"}, "point") == "point"
                   ? LoadSpec::Kind::Point
                   : LoadSpec::Kind::Distributed;
      l.beam = findBeam(r, scene.spec);
      if (l.kind == LoadSpec::Kind::Point) {
        l.at = readAt(r, beamLength(scene.spec.beams[l.beam]));
        if (r.has("force")) {
          const auto f = r.numbers("force", 2);
          l.force = {f[0], f[1]};
        }
        l.moment = r.number("moment", 0.0);
      } else {
        if (r.has("q")) {
          const auto q = r.numbers("q", 2);
          l.q = {q[0], q[1]};
        }
        l.m = r.number("m", 0.0);
      }
      if (const toml::table* h = r.table("history")) history(*h, r.keyPath("history"), l.history);
      r.finish();
      scene.spec.loads.push_back(l);
    }
  }
};

}  // namespace

Scene parseScene(const std::string& text, const std::string& file,
                 const std::vector<std::string>& sets) {
  Scene scene;
  scene.file = file;
  scene.ctx.file = file;
  if (text.size() > kMaxSceneBytes)
    throw SceneError(file, "",
                     "scene file larger than " + std::to_string(kMaxSceneBytes >> 20) + " MiB");
  if (const auto p = nonAsciiOutsideStrings(text))
    throw SceneError(file + ":" + std::to_string(p->line) + ":" + std::to_string(p->column), "",
                     "TOML syntax error: a non-ASCII character outside a string or comment");
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(file));
  } catch (const toml::parse_error& e) {
    std::ostringstream where;
    where << file << ":" << e.source().begin.line << ":" << e.source().begin.column;
    throw SceneError(where.str(), "", "TOML syntax error: " + std::string(e.description()));
  }
  for (const auto& s : sets) applyOverride(root, s, scene.ctx);
  TableReader r(root, "", scene.ctx);
  Loader loader{scene};
  scene.title = r.string("title", "");
  r.string("description", "");
  loader.solver(r);
  loader.beams(r);
  loader.supports(r);
  loader.loads(r);
  loader.joints(r);
  loader.masses(r);
  loader.drives(r);
  loader.gravity(r);
  loader.initial(r);
  if (const toml::table* v = r.table("view")) {
    TableReader vr(*v, "view", scene.ctx);
    // centre and width together, or neither (the run's bounding box is framed).
    if (vr.has("centre") || vr.has("width")) {
      const auto c = vr.numbers("centre", 2);
      scene.view.given = true;
      scene.view.centre = {c[0], c[1]};
      scene.view.width = vr.number("width");
      if (!(scene.view.width > 0.0)) vr.fail("width", "must be positive");
    }
    scene.view.scaleBar = vr.boolean("scale_bar", true);
    scene.view.grid = vr.boolean("grid", false);
    vr.finish();
  }
  // [reference]: a closed form computed from each study case's data (closed_form = NAME), or
  // values of study metrics for the file's own data, e.g. "cantilever.end.v" = -625.04.
  if (const toml::table* ref = r.table("reference")) {
    TableReader rr(*ref, "reference", scene.ctx);
    for (const auto& [k, v] : *ref) {
      const std::string key(k.str());
      if (key == "source")
        scene.referenceSource = rr.string("source");
      else if (key == "closed_form")
        scene.referenceClosedForm =
            rr.choice("closed_form", {"timoshenko_cantilever", "euler_bernoulli_cantilever"});
      else
        scene.reference[key] = rr.number(key);
    }
    // A computed closed form and values written for the file's own data do not mix.
    if (!scene.referenceClosedForm.empty() && !scene.reference.empty())
      rr.fail(scene.reference.begin()->first, "give closed_form or values, not both");
    rr.finish();
  }
  r.finish();
  return scene;
}

std::string readSceneText(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SceneError(file, "", "cannot open the scene file");
  std::ostringstream buf;
  char chunk[65536];
  std::size_t total = 0;
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    total += static_cast<std::size_t>(in.gcount());
    if (total > kMaxSceneBytes)
      throw SceneError(file, "",
                       "scene file larger than " + std::to_string(kMaxSceneBytes >> 20) + " MiB");
    buf.write(chunk, in.gcount());
  }
  if (in.bad()) throw SceneError(file, "", "cannot read the scene file");
  return buf.str();
}

Scene loadScene(const std::string& file, const std::vector<std::string>& sets) {
  return parseScene(readSceneText(file), file, sets);
}

SceneError locate(const Scene& scene, const ModelError& e) {
  std::string k = e.key;
  while (!k.empty()) {
    const std::string loc = scene.ctx.locate(k, nullptr);
    if (loc != scene.file) return SceneError(loc, e.key, e.what());
    const auto dot = k.rfind('.');
    k = dot == std::string::npos ? std::string() : k.substr(0, dot);
  }
  return SceneError(scene.file, e.key, e.what());
}

Model buildModel(const Scene& scene) {
  try {
    return Model::build(scene.spec);
  } catch (const ModelError& e) {
    throw locate(scene, e);
  }
}

}  // namespace efgsim
