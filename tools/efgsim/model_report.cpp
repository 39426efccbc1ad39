#include "tools/efgsim/model_report.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace efgsim {
namespace {

const char* methodName(ShapeMethod m, BoundaryMethod b) {
  if (m == ShapeMethod::Fem) return "FEM, 2-node linear elements";
  switch (b) {
    case BoundaryMethod::Modified:
      return "EFG, modified shape function N* (physical end values)";
    case BoundaryMethod::Penalty:
      return "EFG, plain MLS shape functions, penalty method";
    case BoundaryMethod::Lagrange:
      return "EFG, plain MLS shape functions, Lagrange multipliers";
  }
  return "";
}

std::string plural(int n, const char* one, const char* many) {
  return fmt::format("{} {}", n, n == 1 ? one : many);
}

// Gauss points at which the strain energy (Eq. 39) is evaluated: one pass over the bending
// table, and a second over the membrane table where axial and shear use fewer points.
int gaussPoints(const Beam& b) {
  return b.bending->points() + (b.membrane == b.bending ? 0 : b.membrane->points());
}

// "the slider point of joint 'B'" for the dependent parameters of a beam.
std::string dependentOf(const Model& model, int beam) {
  std::string out;
  for (const Joint& j : model.joints)
    if (j.slider == beam) out += (out.empty() ? "" : ", ") + fmt::format("joint '{}'", j.name);
  return out;
}

// The report's text, a line at a time.
struct Report {
  std::string text;
  void line(const std::string& s) { text += s + "\n"; }
};

// The integrator, and for generalized-alpha its coefficients (engine/generalized_alpha.hpp).
std::string integratorText(const SolverSpec& s) {
  if (s.integrator == SolverSpec::Integrator::Rk4) return "RK4";
  if (s.integrator == SolverSpec::Integrator::DormandPrince54) return "Dormand-Prince 5(4)";
  const AlphaCoefficients c = alphaCoefficients(s.rhoInf);
  return fmt::format(
      "generalized-alpha (implicit; rho_inf = {:g}: alpha_m = {:.6g}, alpha_f = {:.6g}, "
      "beta = {:.6g}, gamma = {:.6g})",
      s.rhoInf, c.alphaM, c.alphaF, c.beta, c.gamma);
}

// The scene's name and title and the solver: static (linear or Newton) or dynamic (integrator,
// step, t_end).
void solverLines(Report& r, const Scene& scene, const SolverSpec& s, const Simulator* sim) {
  r.line(
      fmt::format("scene {}{}", scene.file, scene.title.empty() ? "" : " (" + scene.title + ")"));
  if (s.kind == SolverKind::Static)
    r.line(fmt::format(
        "solver: static, {}",
        s.linear ? "linear (linearised Timoshenko beam)"
                 : fmt::format("geometrically nonlinear, Newton, {} load steps", s.loadSteps)));
  else
    r.line(fmt::format("solver: dynamic, {}, dt = {}{}, t_end = {}", integratorText(s),
                       sim ? fmt::format("{:.6g}", sim->dt()) : std::string("?"),
                       s.autoDt ? " (auto)" : "", s.tEnd));
}

// Each beam: section (and density, dynamic), method, nodes and Gauss points, support radius,
// penalty, unknowns. Returns the Gauss points of all beams.
int beamLines(Report& r, const Scene& scene, const Model& model, bool dynamic) {
  int gauss = 0;
  for (std::size_t i = 0; i < model.beams.size(); ++i) {
    const Beam& b = model.beams[i];
    const auto& d = scene.spec.beams[i].disc;
    r.line(fmt::format("beam '{}': L = {:g}, phi0 = {:g} rad, EA = {:g}, GA = {:g}, EI = {:g}{}",
                       b.name, b.length, b.phi0, b.section.EA, b.section.GA, b.section.EI,
                       dynamic ? fmt::format(", rhoA = {:g}, rhoI = {:g}", b.rhoA, b.rhoI) : ""));
    r.line(fmt::format("  {}", methodName(d.method, b.boundary)));
    r.line(
        fmt::format("  {} nodes, {} Gauss points for bending ({} per cell), {} for axial and shear",
                    b.nodes(), b.bending->points(), d.gauss, b.membrane->points()));
    if (d.method == ShapeMethod::Efg)
      r.line(fmt::format("  support radius r = {:g} (r/L = {:g}), at most {} nodes per point",
                         d.support, d.support / b.length, b.shape->maxSupport()));
    if (b.boundary == BoundaryMethod::Penalty)
      r.line(fmt::format("  penalty factor {:g}", b.penalty));
    const Model::BeamDofs dofs = model.dofs(static_cast<int>(i));
    std::string rest;
    if (dofs.fixed > 0) rest += fmt::format(", {} fixed by supports", dofs.fixed);
    if (dofs.shared > 0)
      rest += fmt::format(
          ", {} shared (one unknown with a parameter of a pin, weld or skew roller)", dofs.shared);
    if (dofs.dependent > 0)
      rest += fmt::format(", {} dependent (the slider point of {})", dofs.dependent,
                          dependentOf(model, static_cast<int>(i)));
    r.line(fmt::format("  unknowns: {} of its {} parameters (u, v, phi per node){}", dofs.free,
                       b.params(), rest));
    gauss += gaussPoints(b);
  }
  return gauss;
}

// Each joint: what slides along what, its unknown (Eq. 31-32), its end stops and mass matrix.
void jointLines(Report& r, const Model& model) {
  const SolverSpec& s = model.solver;
  for (const Pin& p : model.pins) {
    const bool rigid = p.kind == PinSpec::Kind::Rigid;
    r.line(fmt::format("joint '{}': {}, x = {:g} of '{}' on x = {:g} of '{}'", p.name,
                       rigid ? "rigid" : "revolute", p.at[0], model.beams[p.beam[0]].name, p.at[1],
                       model.beams[p.beam[1]].name));
    r.line(fmt::format("  eliminated: {}: one unknown each for both beams (engine/pin_joint.hpp)",
                       rigid ? "u, v and phi" : "u and v (phi free on each side)"));
  }
  for (const Joint& j : model.joints) {
    const Beam& M = model.beams[j.slider];
    const Beam& N = model.beams[j.rail];
    r.line(
        fmt::format("joint '{}': translational, the point x = {:g} of '{}' slides along '{}' "
                    "from x = {:g}",
                    j.name, j.sliderX, M.name, N.name, j.railX0));
    r.line(
        fmt::format("  unknowns: 1 sliding coordinate xi (index {}); u, v of '{}' at x = {:g} "
                    "eliminated (Eq. 31-32)",
                    j.xi, M.name, j.sliderX));
    if (j.stop) {
      std::string how =
          s.integrator == SolverSpec::Integrator::GeneralizedAlpha
              ? std::string(
                    "its spring inside the implicit step (in the iteration matrix); contacts "
                    "recorded from the steps' ends, not located inside a step")
          : s.integrator == SolverSpec::Integrator::DormandPrince54
              ? std::string(
                    "the adaptive steps; contacts recorded from the steps' ends, not located "
                    "inside a step")
          : s.stopIntegration == SolverSpec::StopIntegration::Substeps
              ? fmt::format(
                    "contact events located in the step, RK4 sub-steps "
                    "omega_stop dt_sub = {:g} between them",
                    Simulator::kEngagedStepFactor)
              : "impulse split (the stop's exact flow)";
      r.line(fmt::format("  end stops: k = {:g} within {:g} of either end of '{}'; engaged: {}",
                         j.stopStiffness, j.stopGap, N.name, how));
    } else {
      r.line(
          "  end stops: none (nothing stops the slider at the rail's ends; leaving the rail "
          "is a solver failure)");
    }
    r.line(
        fmt::format("  mass matrix: {}", s.jointMass == SolverSpec::JointMass::Exact
                                             ? "exact M(q) = J' M J with velocity-quadratic terms"
                                             : "the paper's constant M(q0)"));
  }
}

// Point masses, gravity and the supports whose reactions are recorded; nothing without them
// (a scene without gravity runs no gravity code).
void massAndGravityLines(Report& r, const Model& model) {
  for (const PointMass& p : model.masses)
    r.line(
        fmt::format("mass '{}': m = {:g}, J = {:g} at x = {:g} of '{}' (its node {}): on the "
                    "diagonal of the mass matrix (u, v: m; phi: J)",
                    p.name, p.m, p.J, p.at, model.beams[p.beam].name, p.node));
  if (model.hasGravity)
    r.line(
        fmt::format("gravity: g = ({:g}, {:g}) on rhoA and {}, a constant consistent load "
                    "added per right-hand side; a potential, E_gravity = -f_g . d (not in "
                    "W_ext)",
                    model.gravity.x(), model.gravity.y(),
                    plural(static_cast<int>(model.masses.size()), "point mass", "point masses")));
  const char* component[3] = {"u", "v", "phi"};
  for (const Drive& d : model.drives)
    r.line(
        fmt::format("drive '{}': {} of '{}' at x = {:g} prescribed, {}; coordinate {} is "
                    "carried at g(t), not an unknown (engine/drive.hpp)",
                    d.name, component[d.component], model.beams[d.beam].name, d.at,
                    d.profile.describe(), d.coordinate));
  auto names = [](const auto& list) {
    std::string out;
    for (const auto& x : list)
      if (!x.name.empty()) out += (out.empty() ? "'" : ", '") + x.name + "'";
    return out;
  };
  std::vector<std::string> parts;
  if (const std::string n = names(model.supports); !n.empty()) parts.push_back("supports " + n);
  if (const std::string n = names(model.pins); !n.empty()) parts.push_back("joint forces " + n);
  if (const std::string n = names(model.drives); !n.empty()) parts.push_back("drives " + n);
  if (!parts.empty()) {
    std::string line = "reactions in history.csv (dynamic): ";
    for (std::size_t i = 0; i < parts.size(); ++i) line += (i ? "; " : "") + parts[i];
    r.line(line + ", evaluated at history rows only");
  }
  if (model.initial.isStatic) {
    r.line(std::string("initial: at rest in the static equilibrium under the loads at t = 0") +
           (model.hasGravity ? " and gravity" : ""));
  } else if (model.initial.given) {
    const InitialSpec& in = model.initial;
    r.line(fmt::format(
        "initial: a rigid motion, v = ({:g}, {:g}), omega = {:g} about ({:g}, {:g}); "
        "checked against the supports and joints",
        in.velocity.x(), in.velocity.y(), in.angularVelocity, in.about.x(), in.about.y()));
  }
}

// The count of unknowns: free parameters, sliding coordinates, multipliers; penalty constraints.
void unknownsLine(Report& r, const Model& model) {
  const int xis = static_cast<int>(model.joints.size());
  const int penalty = static_cast<int>(model.constraints.size()) - model.lagrangeCount();
  const int driven = static_cast<int>(model.drives.size());
  r.line(fmt::format(
      "unknowns: {} = {} free parameters + {}{}{}{}",
      model.freeSize - driven + model.lagrangeCount(), model.freeSize - xis - driven,
      plural(xis, "sliding coordinate", "sliding coordinates"),
      model.lagrangeCount() > 0
          ? " + " + plural(model.lagrangeCount(), "Lagrange multiplier", "Lagrange multipliers")
          : "",
      penalty > 0 ? "; " + plural(penalty, "penalty constraint", "penalty constraints") : "",
      driven > 0 ? "; " + plural(driven, "coordinate", "coordinates") + " prescribed by drives"
                 : ""));
}

// Generalized-alpha's Newton iteration per step (engine/generalized_alpha.hpp): what each
// iteration evaluates and solves with.
void newtonLines(Report& r, const Model& model, const Dynamics& dyn) {
  const SolverSpec& s = model.solver;
  const AlphaCoefficients c = alphaCoefficients(s.rhoInf);
  const double betaPrime = c.beta * (1.0 - c.alphaF) / (1.0 - c.alphaM);
  const int n = dyn.size();
  std::string K = "the beams' analytic tangent (Eq. 39)";
  if (!model.joints.empty()) K += " through the joints' J";
  if (model.constraints.size() > 0) K += ", the penalty rows";
  if (model.anyStop()) K += ", the engaged end stops' springs";
  r.line(fmt::format(
      "per implicit step: Newton on R(x) = x - M^-1 Q at t_(n+1) for x = qdd_(n+1), from "
      "x = qdd_n; each iteration evaluates R (one right-hand side, as one RK4 stage) and "
      "solves (M + beta' h^2 K) dx = -M R with an LU factor (partial pivoting) of the dense "
      "{} x {} iteration matrix, beta' = beta (1 - alpha_f) / (1 - alpha_m) = {:.6g}, K = {}",
      n, n, betaPrime, K));
  const std::string refresh =
      s.newtonUpdate == SolverSpec::NewtonUpdate::Full
          ? std::string("at every iteration (full Newton)")
          : fmt::format(
                "when an iteration reduces the error by less than a factor {:g}, when h "
                "or an end stop's side changes (modified Newton; otherwise kept across "
                "steps)",
                1.0 / GeneralizedAlpha::kSlowContraction);
  r.line(fmt::format(
      "  the factor is refreshed {}; converged when what R (or the last correction, made with a "
      "fresh matrix or while contracting) does to the step's end, max_i |R_i| / scale_i x "
      "max(beta' h^2, gamma' h / (max_j |qdot_j| / scale_j + 1 / t_end)), is <= tolerance = {:g} "
      "(scale: the largest beam length for lengths, 1 rad for rotations), at most {} iterations",
      refresh, s.tolerance, s.maxIterations));
}

// Runs the first steps of generalized-alpha on a fresh simulator (a copy of the initial state)
// and says what Newton did per step.
void measuredNewtonLine(Report& r, const Simulator& sim) {
  constexpr long kSteps = 50;
  Simulator trial(sim.sharedDynamics(), sim.solver());
  State st = trial.dynamics().initialState();
  std::string failed;
  while (st.step < kSteps && !trial.finished(st))
    if (!trial.advance(st)) {
      failed = "; then the step failed: " + trial.failure().message;
      break;
    }
  const NewtonCounts& n = trial.newtonCounts();
  const double steps = static_cast<double>(std::max(1L, n.steps));
  r.line(fmt::format(
      "newton: measured over the first {} steps (to t = {:.6g}): {:.3g} iterations, {:.3g} "
      "residuals "
      "and {:.3g} factorizations per step ({} iterations, {} residuals, {} factorizations){}",
      st.step, st.t, static_cast<double>(n.iterations) / steps,
      static_cast<double>(n.residuals) / steps, static_cast<double>(n.factorizations) / steps,
      n.iterations, n.residuals, n.factorizations, failed));
}

// What a run evaluates (static: energy, forces, stiffness and the LU; dynamic: forces per
// right-hand side, the mass matrix and its factor, the joints), and what it does not build.
void evaluatedLines(Report& r, const Model& model, const Dynamics* dyn, bool dynamic, int gauss) {
  const SolverSpec& s = model.solver;
  const int xis = static_cast<int>(model.joints.size());
  const int n = model.freeSize;
  std::vector<std::string> notBuilt;
  if (!dynamic) {
    r.line(fmt::format(
        "evaluated: strain energy, internal forces and tangent stiffness (Eq. 39) "
        "at {} Gauss points {}; {}; sparse LU of {} unknowns",
        gauss, s.linear ? "once" : "per Newton iteration",
        plural(static_cast<int>(model.loads.size()), "load", "loads"), n + model.lagrangeCount()));
    notBuilt.push_back("mass matrix (static)");
  } else {
    std::string mass = fmt::format(
        "consistent mass matrix {} x {}, banded LDL^T (half-bandwidth "
        "{}) factored once",
        n, n, dyn->massHalfBandwidth());
    if (xis > 0)
      mass += s.jointMass == SolverSpec::JointMass::Exact
                  ? fmt::format(
                        ", M(q) = M1 + a rank-{} term: xi eliminated, then a rank-{} "
                        "Woodbury update per right-hand side",
                        2 * xis, xis)
                  : fmt::format(", M(q)'s rank-{} term frozen at q0", 2 * xis);
    if (model.lagrangeCount() > 0)
      mass += fmt::format(", {} projected out",
                          plural(model.lagrangeCount(), "constraint", "constraints"));
    r.line(
        fmt::format("evaluated per right-hand side: internal forces (Eq. 39) at {} Gauss points; "
                    "{}; {}",
                    gauss, plural(static_cast<int>(model.loads.size()), "load", "loads"), mass));
    for (const Joint& j : model.joints)
      r.line(fmt::format("  joint '{}': the rail's N, N', N'' at the slider point{}", j.name,
                         j.stop ? "; its end stop's force" : ""));
    if (s.integrator == SolverSpec::Integrator::GeneralizedAlpha) newtonLines(r, model, *dyn);
  }
  if (xis == 0) notBuilt.push_back("sliding coordinates (no translational joints)");
  if (!model.anyStop())
    notBuilt.push_back(xis == 0 ? "end stops (no translational joints)"
                                : "end stops (no joint has one)");
  if (!notBuilt.empty()) {
    std::string nb;
    for (const auto& x : notBuilt) nb += (nb.empty() ? "" : ", ") + x;
    r.line("not built: " + nb);
  }
}

// A dynamic scene's base step against its stability limit at t = 0, the end stops' frequency
// (and sub-steps), and a slider that starts inside a stop's gap.
void stabilityLines(Report& r, const Model& model, const Dynamics& dyn, const Simulator& sim) {
  const SolverSpec& s = model.solver;
  const StepLimit& l = sim.initialLimit();
  const Eigen::VectorXd q0 = dyn.initialState().q;
  r.line(fmt::format(
      "stability: highest frequency {:.6g} rad/time at t = 0 (end stops excluded); "
      "{} limit dt = {:.6g}; dt = {:.6g} is {:.3g} of it{}",
      l.omegaMax, l.verlet ? "impulse split (Stormer-Verlet)" : "RK4", l.limit(), sim.dt(),
      sim.dt() / l.limit(),
      sim.implicit() ? " (for information: generalized-alpha is implicit, dt may exceed the "
                       "explicit limit)"
      : s.integrator != SolverSpec::Integrator::Rk4 ? " (adaptive: the initial step)"
      : sim.dt() > l.limit() ? " -- warning: above the limit, the run will likely blow up"
                             : ""));
  if (model.anyStop()) {
    const double w = dyn.stopFrequency(q0);
    std::string extra;
    if (s.integrator == SolverSpec::Integrator::Rk4 &&
        s.stopIntegration == SolverSpec::StopIntegration::Substeps)
      extra = fmt::format(
          ", an engagement lasts about pi / omega_stop = {:.3g}: {} RK4 sub-steps",
          std::acos(-1.0) / w,
          static_cast<long>(std::ceil(std::acos(-1.0) / Simulator::kEngagedStepFactor)));
    r.line(fmt::format("  end stops: omega_stop = {:.4g} rad/time at t = 0 (the stiffest){}", w,
                       extra));
  }
  for (std::size_t k = 0; k < model.joints.size(); ++k) {
    const Joint& j = model.joints[k];
    if (j.stop && dyn.stopSide(static_cast<int>(k), q0) != 0) {
      const double f = dyn.stopForce(static_cast<int>(k), q0);
      r.line(
          fmt::format("  note: the slider of joint '{}' starts inside the stop's gap: the "
                      "spring is compressed by {:g} (force {:.4g}, E_stop = {:.4g}) at t = 0",
                      j.name, std::abs(f) / j.stopStiffness, std::abs(f), dyn.stopEnergy(q0)));
    }
  }
  if (sim.implicit()) measuredNewtonLine(r, sim);
}

}  // namespace

std::string modelReport(const Scene& scene, const Model& model, const Dynamics* dyn,
                        const Simulator* sim) {
  Report r;
  const SolverSpec& s = model.solver;
  const bool dynamic = s.kind == SolverKind::Dynamic && dyn && sim;
  solverLines(r, scene, s, sim);
  const int gauss = beamLines(r, scene, model, dynamic);
  jointLines(r, model);
  massAndGravityLines(r, model);
  unknownsLine(r, model);
  evaluatedLines(r, model, dyn, dynamic, gauss);
  if (dynamic) stabilityLines(r, model, *dyn, *sim);
  r.line(fmt::format("loads: {}", model.loads.size()));
  return r.text;
}

}  // namespace efgsim
