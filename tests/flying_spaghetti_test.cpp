#include <gtest/gtest.h>

#include <cmath>

#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

// The scene of the paper (scenes/flying_spaghetti.toml) with overrides, run to `tEnd`; calls
// `at(state, observables)` at the end of every step.
template <class F>
void runSpaghetti(const std::vector<std::string>& sets, double tEnd, F at) {
  const Scene scene = loadScene(test::scenepath("flying_spaghetti.toml"), sets);
  const Model model = buildModel(scene);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(model));
  const Dynamics& dyn = *dynamics;
  SolverSpec spec = model.solver;
  spec.tEnd = tEnd;
  Simulator sim(dynamics, spec);
  State s = dyn.initialState();
  while (!sim.finished(s)) {
    ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    at(s, dyn);
  }
}

std::vector<std::string> resolution(const std::string& method, int nodes, double dt) {
  const std::string k = "beam.spaghetti.discretization.";
  const double h = 10.0 / (nodes - 1);
  return {k + "method=" + method, k + "nodes=" + std::to_string(nodes),
          k + "cells=" + std::to_string(nodes - 1), k + "support=" + std::to_string(5.0 * h),
          "solver.dt=" + std::to_string(dt)};
}

Eigen::Vector2d tipAt(const std::vector<std::string>& sets, double t) {
  Eigen::Vector2d tip = Eigen::Vector2d::Constant(NAN);
  runSpaghetti(sets, t, [&](const State& s, const Dynamics& dyn) {
    if (s.t == t) tip = observe(dyn, s).beams[0].end.head<2>();
  });
  return tip;
}

}  // namespace

// Partition of unity makes the internal forces sum to zero, so the centre of mass moves as a
// particle of mass rhoA L under F = (8, 0) for 0 <= t <= 2.5: x = x0 + F t^2 / (2 m), then
// uniformly. RK4 integrates this quadratic exactly; the pulse's end is a step boundary.
TEST(FlyingSpaghetti, CentreOfMassFollowsImpulse) {
  for (const char* method : {"efg", "fem"}) {
    const double m = 10.0, F = 8.0, tau = 2.5;
    double maxErr = 0.0, maxPErr = 0.0;
    runSpaghetti(
        {std::string("beam.spaghetti.discretization.method=") + method}, 4.0,
        [&](const State& s, const Dynamics& dyn) {
          if (s.step % 50 != 0) return;
          const Observables o = observe(dyn, s);
          const double t = s.t;
          const double x = t <= tau ? 3.0 + F * t * t / (2 * m)
                                    : 3.0 + F * tau * tau / (2 * m) + F * tau / m * (t - tau);
          maxErr = std::max({maxErr, std::abs(o.beams[0].centreOfMass.x() - x),
                             std::abs(o.beams[0].centreOfMass.y() - 4.0)});
          const double P = F * std::min(t, tau);
          maxPErr = std::max({maxPErr, std::abs(o.momentum.x() - P), std::abs(o.momentum.y())});
        });
    EXPECT_LT(maxErr, 1e-11) << method;   // positions ~10: round-off over 4000 steps
    EXPECT_LT(maxPErr, 1e-11) << method;  // momentum ~20
  }
}

// After the pulse no load acts: linear momentum is a linear invariant, which RK4 preserves to
// round-off. Angular momentum is quadratic, preserved by RK4 only to its truncation error:
// the drift is tiny and falls by about 2^4 when dt halves.
TEST(FlyingSpaghetti, MomentaAreConstantAfterTheLoadStops) {
  std::vector<double> hDrift;
  for (double dt : {1e-3, 5e-4}) {
    Eigen::Vector2d P0;
    double H0 = 0.0, pDrift = 0.0, hMax = 0.0;
    runSpaghetti({"solver.dt=" + std::to_string(dt)}, 5.0,
                 [&](const State& s, const Dynamics& dyn) {
                   if (s.t < 2.5 || s.step % 20 != 0) return;
                   const Observables o = observe(dyn, s);
                   if (s.t == 2.5 || H0 == 0.0) {
                     P0 = o.momentum;
                     H0 = o.angularMomentum;
                   }
                   pDrift = std::max(pDrift, (o.momentum - P0).cwiseAbs().maxCoeff());
                   hMax = std::max(hMax, std::abs(o.angularMomentum - H0) / std::abs(H0));
                 });
    EXPECT_LT(pDrift, 1e-12 * 20.0) << "dt = " << dt;
    EXPECT_LT(hMax, 1e-8) << "dt = " << dt;
    hDrift.push_back(hMax);
  }
  EXPECT_LT(hDrift[1], hDrift[0] / 8.0) << "angular momentum drift is RK4 truncation error";
}

// EFG (41 nodes, r = 5 h) and FEM (81 nodes) agree on the tip at t = 2.5 and t = 5. The
// converged tip (FEM 161 nodes, see docs/results/flying_spaghetti.md) is within 1e-3 of
// EFG 41 and 5e-3 of FEM 81, so they must agree to 0.01 (0.1% of L).
TEST(FlyingSpaghetti, EfgAndFemAgreeOnTheTip) {
  for (double t : {2.5, 5.0}) {
    const Eigen::Vector2d efg = tipAt(resolution("efg", 41, 2.5e-4), t);
    const Eigen::Vector2d fem = tipAt(resolution("fem", 81, 2.5e-4), t);
    EXPECT_LT((efg - fem).norm(), 0.01)
        << "t = " << t << " efg " << efg.transpose() << " fem " << fem.transpose();
  }
}

// Refining EFG nodes at a fixed r/h converges: successive differences shrink.
TEST(FlyingSpaghetti, NodeRefinementConverges) {
  const Eigen::Vector2d a = tipAt(resolution("efg", 11, 1e-3), 2.5);
  const Eigen::Vector2d b = tipAt(resolution("efg", 21, 1e-3), 2.5);
  const Eigen::Vector2d c = tipAt(resolution("efg", 41, 2.5e-4), 2.5);
  EXPECT_LT((c - b).norm(), 0.25 * (b - a).norm());
  EXPECT_LT((c - b).norm(), 0.02);
}

// 3- and 7-point Gauss at the paper's resolution: the paper finds no significant difference.
TEST(FlyingSpaghetti, GaussPointsChangeLittleAtThePapersResolution) {
  const Eigen::Vector2d g3 = tipAt({}, 2.5);
  const Eigen::Vector2d g7 = tipAt({"beam.spaghetti.discretization.gauss=7"}, 2.5);
  EXPECT_LT((g3 - g7).norm(), 0.05) << g3.transpose() << " / " << g7.transpose();
}
