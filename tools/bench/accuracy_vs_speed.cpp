// Issue 16's measurements (a program that prints what it measured, not a test):
//  1. error against wall time for RK4 and generalized-alpha (rho_inf = 1, 0.9, 0.5) on the
//     flying spaghetti, the translational joint and the slender cantilever (L/H = 1000), at dt
//     from below the RK4 limit up to 100 times it, each against RK4 at a small step;
//  2. the numerical dissipation: the energy decay per step of a free vibration in one mode of a
//     linear cantilever against the spectral radius of Chung and Hulbert's amplification matrix.
// Prints markdown tables (docs/results/accuracy-vs-speed.md).
//   ./build/tools/efgsim_accuracy [spaghetti|joint|slender|dissipation ...]   (default: all)
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "tools/scene/scene_loader.hpp"

namespace {

using namespace efgsim;

std::string scenePath(const std::string& name) {
  return std::string(EFGSIM_SOURCE_DIR) + "/scenes/" + name;
}

// A scene, what is compared and how it is normalised.
struct Case {
  std::string title, scene;
  double tEnd = 0.0;
  int samples = 100;  // comparison times, equally spaced in (0, t_end]
  // The compared quantity at a state (a vector: the tip's x and y, or xi, or v).
  std::function<Eigen::VectorXd(const Dynamics&, const State&)> observe;
  // The error's scale from the reference history.
  std::function<double(const std::vector<Eigen::VectorXd>&)> scale;
  std::string errorName;
  bool reference = false;  // set for the reference run: no wall-time cap
};

struct Run {
  std::string integrator;
  double rho = 0.0, dt = 0.0, wall = 0.0, error = NAN;
  bool ok = false;
  long steps = 0;
  double iterations = 0.0, factorizations = 0.0;  // per implicit step
  std::vector<Eigen::VectorXd> history;
  std::string failure;
};

Run simulate(const Case& c, const std::string& integrator, double rho, double dt) {
  std::vector<std::string> sets{"solver.integrator=" + integrator,
                                "solver.dt=" + std::to_string(dt),
                                "solver.t_end=" + std::to_string(c.tEnd)};
  char buf[64];
  std::snprintf(buf, sizeof buf, "solver.dt=%.17g", dt);
  sets[1] = buf;
  if (integrator == "generalized_alpha") sets.push_back("solver.rho_inf=" + std::to_string(rho));
  const Model model = buildModel(loadScene(scenePath(c.scene), sets));
  const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(model));
  Simulator sim(dyn, model.solver);
  std::vector<double> times;
  for (int k = 1; k <= c.samples; ++k) times.push_back(c.tEnd * k / c.samples);
  Run r;
  r.integrator = integrator;
  r.rho = rho;
  r.dt = dt;
  r.history.assign(times.size(), Eigen::VectorXd());
  sim.setLandingTimes(times,
                      [&](std::size_t k, const State& s) { r.history[k] = c.observe(*dyn, s); });
  State s = dyn->initialState();
  const auto t0 = std::chrono::steady_clock::now();
  r.ok = true;
  // A run is given kMaxWall seconds (a generalized-alpha run halving its steps at every
  // contact can take minutes): one that needs more is reported as stopped.
  constexpr double kMaxWall = 30.0;
  while (!sim.finished(s)) {
    if (!sim.advance(s)) {
      r.ok = false;
      r.failure = sim.failure().message.substr(0, 80);
      break;
    }
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > kMaxWall &&
        !c.reference) {
      r.ok = false;
      r.failure = "stopped after 30 s at t = " + std::to_string(s.t);
      break;
    }
  }
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.steps = s.step;
  if (sim.implicit()) {
    const NewtonCounts& n = sim.newtonCounts();
    r.iterations = static_cast<double>(n.iterations) / static_cast<double>(std::max(1L, n.steps));
    r.factorizations =
        static_cast<double>(n.factorizations) / static_cast<double>(std::max(1L, n.steps));
  }
  return r;
}

double errorOf(const Run& r, const Run& ref, double scale) {
  double e = 0.0;
  for (std::size_t k = 0; k < ref.history.size(); ++k) {
    if (r.history[k].size() == 0) return NAN;
    e = std::max(e, (r.history[k] - ref.history[k]).cwiseAbs().maxCoeff());
  }
  return e / scale;
}

double rk4Limit(const Case& c) {
  const Model model = buildModel(loadScene(scenePath(c.scene), {"solver.integrator=rk4"}));
  const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(model));
  return Simulator(dyn, model.solver).initialLimit().limit();
}

std::string label(const Run& r) {
  if (r.integrator == "rk4") return "RK4";
  char b[48];
  std::snprintf(b, sizeof b, "GA rho %.1f", r.rho);
  return b;
}

// Every run of a case, then the cheapest run at each accuracy.
void measure(const Case& c, double refFactor, const std::vector<double>& rk4Factors,
             const std::vector<double>& gaFactors) {
  const double limit = rk4Limit(c);
  std::printf("\n### %s\n\nRK4 limit dt = %.4g (at t = 0, end stops excluded); error: %s\n\n",
              c.title.c_str(), limit, c.errorName.c_str());
  Case rc = c;
  rc.reference = true;
  const Run ref = simulate(rc, "rk4", 0.0, refFactor * limit);
  if (!ref.ok) {
    std::printf("reference failed: %s\n", ref.failure.c_str());
    return;
  }
  const double scale = c.scale(ref.history);
  std::printf("reference: RK4 at dt = %.4g (%.3g x the limit), %ld steps, %.2f s\n\n", ref.dt,
              refFactor, ref.steps, ref.wall);
  std::printf(
      "| integrator | dt / RK4 limit | dt | steps | wall [s] | error | Newton it./step | "
      "factorizations/step |\n|---|---|---|---|---|---|---|---|\n");
  std::vector<Run> runs;
  for (double f : rk4Factors) runs.push_back(simulate(c, "rk4", 0.0, f * limit));
  for (double rho : {1.0, 0.9, 0.5})
    for (double f : gaFactors) runs.push_back(simulate(c, "generalized_alpha", rho, f * limit));
  for (Run& r : runs) {
    r.error = r.ok ? errorOf(r, ref, scale) : NAN;
    std::printf("| %s | %g | %.4g | %ld | %.3f | %s | %s | %s |\n", label(r).c_str(), r.dt / limit,
                r.dt, r.steps, r.wall,
                r.ok ? (std::to_string(r.error).c_str()) : ("failed: " + r.failure).c_str(),
                r.integrator == "rk4" ? "" : std::to_string(r.iterations).substr(0, 4).c_str(),
                r.integrator == "rk4" ? "" : std::to_string(r.factorizations).substr(0, 5).c_str());
  }
  std::printf("\ncheapest run within each error:\n\n| error | run | wall [s] |\n|---|---|---|\n");
  for (double tol : {1e-2, 1e-3, 1e-4}) {
    const Run* best = nullptr;
    for (const Run& r : runs)
      if (r.ok && r.error <= tol && (!best || r.wall < best->wall)) best = &r;
    if (best)
      std::printf("| %g | %s at dt = %.4g (%g x the limit) | %.3f |\n", tol, label(*best).c_str(),
                  best->dt, best->dt / limit, best->wall);
    else
      std::printf("| %g | none of these runs | |\n", tol);
  }
}

Eigen::VectorXd tipXY(const Dynamics& d, const State& s) {
  return observe(d, s).beams[0].end.head<2>();
}

double rangeOf(const std::vector<Eigen::VectorXd>& h) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& v : h) lo = std::min(lo, v.minCoeff()), hi = std::max(hi, v.maxCoeff());
  return hi - lo;
}

// Chung and Hulbert's amplification matrix of x'' + w^2 x = 0 in (x, h v, h^2 a).
Eigen::Matrix3d amplification(double rho, double wh) {
  const AlphaCoefficients c = alphaCoefficients(rho);
  const double W = wh * wh;
  Eigen::Matrix3d L, R;
  L << W * (1.0 - c.alphaF), 0.0, 1.0 - c.alphaM, 1.0, 0.0, -c.beta, 0.0, 1.0, -c.gamma;
  R << -W * c.alphaF, 0.0, -c.alphaM, 1.0, 1.0, 0.5 - c.beta, 0.0, 1.0, 1.0 - c.gamma;
  return L.inverse() * R;
}

// A linear clamped cantilever (21 EFG nodes) vibrating in one mode from rest: the decay per
// step, from a least-squares fit of ln E over the steps after the first 20.
void dissipation() {
  std::printf(
      "\n### Numerical dissipation\n\nlinear cantilever, one mode excited from rest; "
      "measured: exp(slope / 2) of a least-squares line through ln E_n over the steps "
      "fitted (from step 20 to 220 or to where E < 1e-20 E_0); closed form: spectral radius of the "
      "amplification "
      "matrix\n\n| rho_inf | omega h | measured | closed form | steps fitted "
      "|\n|---|---|---|---|---|\n");
  ModelSpec s;
  s.solver.kind = SolverKind::Dynamic;
  s.solver.linear = true;
  s.solver.integrator = SolverSpec::Integrator::GeneralizedAlpha;
  s.solver.tEnd = 1e12;
  s.solver.tolerance = 1e-13;
  BeamSpec b;
  b.name = "b";
  b.end = {10.0, 0.0};
  b.section = {1e4, 1e4, 100.0};
  b.rhoA = 1.0;
  b.rhoI = 0.5;
  b.disc.nodes.clear();
  for (int i = 0; i < 21; ++i) b.disc.nodes.push_back(10.0 * i / 20.0);
  b.disc.cells = b.disc.nodes;
  b.disc.support = 2.5 * 0.5;
  s.beams.push_back(b);
  s.supports.push_back({0, 0.0, {true, true, true}, "support.0", ""});
  for (double rho : {0.0, 0.5, 0.9, 1.0})
    for (double wh : {0.1, 0.3, 1.0, 3.0, 10.0, 100.0, 1000.0}) {
      s.solver.rhoInf = rho;
      s.solver.dt = 1.0;
      const Model probe = Model::build(s);
      const Dynamics pd = Dynamics::build(probe);
      const Eigen::MatrixXd M = pd.generalizedMass(Eigen::VectorXd::Zero(probe.freeSize));
      Eigen::MatrixXd K = Eigen::MatrixXd::Zero(probe.freeSize, probe.freeSize);
      {
        TangentWorkspace tw = pd.tangentWorkspace();
        DynamicsWorkspace ws = pd.workspace();
        Eigen::MatrixXd S(probe.freeSize, probe.freeSize);
        pd.iterationMatrix(Eigen::VectorXd::Zero(probe.freeSize), 1.0, S, tw, ws);
        K = S - M;
      }
      Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(K, M);
      const int mode = 5;
      const double omega = std::sqrt(eig.eigenvalues()[mode]);
      s.solver.dt = wh / omega;
      const Model m = Model::build(s);
      const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(m));
      Simulator sim(dyn, m.solver);
      State st = dyn->initialState();
      st.q = 1e-2 * eig.eigenvectors().col(mode);
      DynamicsWorkspace ws = dyn->workspace();
      const double E0 = dyn->mechanicalEnergy(st.q, st.qdot, ws);
      std::vector<double> E;
      for (int k = 1; k <= 220; ++k) {
        if (!sim.advance(st)) break;
        const double e = dyn->mechanicalEnergy(st.q, st.qdot, ws);
        if (!(e > 1e-20 * E0)) break;
        E.push_back(e);
      }
      // From step 20 (the spurious root has died out), or a third of the way where the energy
      // falls below 1e-20 E_0 sooner.
      const int last = static_cast<int>(E.size()), first = std::min(20, last / 3);
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
      const int n = last - first;
      for (int k = first; k < last; ++k) {
        const double x = k, y = std::log(E[static_cast<std::size_t>(k)]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
      }
      const double slope = n > 2 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : NAN;
      const double radius = amplification(rho, wh).eigenvalues().cwiseAbs().maxCoeff();
      std::printf("| %.1f | %g | %.6f | %.6f | %d..%d |\n", rho, wh, std::exp(0.5 * slope), radius,
                  first + 1, last);
    }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> what(argv + 1, argv + argc);
  if (what.empty()) what = {"dissipation", "spaghetti", "joint", "slender"};
  const std::vector<double> rk4F{0.9, 0.45, 0.225, 0.1125},
      gaF{0.25, 0.5, 1, 2, 5, 10, 20, 50, 100};
  for (const std::string& w : what) {
    if (w == "dissipation") dissipation();
    if (w == "spaghetti")
      measure({"Flying spaghetti (paper Sec. 6.2), to t = 15", "flying_spaghetti.toml", 15.0, 150,
               tipXY, [](const auto&) { return 10.0; },
               "max over 150 times of the tip's |dx|, |dy|, relative to L = 10"},
              1.0 / 64, rk4F, gaF);
    if (w == "joint") {
      auto xi = [](const Dynamics& d, const State& s) {
        return Eigen::VectorXd::Constant(1, s.q[d.model().joints[0].xi]);
      };
      measure({"Translational joint (paper Sec. 6.3), to the first contact (t = 1.3)",
               "translational_joint.toml", 1.3, 130, xi, rangeOf,
               "max over 130 times of |d xi|, relative to xi's range"},
              1.0 / 64, rk4F, gaF);
      measure({"Translational joint (paper Sec. 6.3), to t = 3 (through the contacts)",
               "translational_joint.toml", 3.0, 300, xi, rangeOf,
               "max over 300 times of |d xi|, relative to xi's range"},
              1.0 / 64, rk4F, gaF);
    }
    if (w == "slender") {
      auto tipV = [](const Dynamics& d, const State& s) {
        return Eigen::VectorXd::Constant(1, observe(d, s).beams[0].end.y());
      };
      measure({"Slender cantilever (L/H = 1000), to t = 3", "slender_cantilever.toml", 3.0, 300,
               tipV, [](const std::vector<Eigen::VectorXd>& h) { return rangeOf(h); },
               "max over 300 times of the tip deflection's error, relative to its range"},
              0.5, {0.9}, {10, 100, 1000, 1e4, 1e5});
    }
  }
}
