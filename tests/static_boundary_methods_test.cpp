// Nonlinear statics with each way of imposing the clamp (modified shape function N*, penalty,
// Lagrange multipliers) against closed forms, under refinement. Newton's convergence test must
// measure the physical residual: relative to the penalty terms (alpha ~ 1e7 EA/h^2) a load
// increment once passed with no iteration at all, and the error grew with refinement.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/static_solver.hpp"
#include "tests/test_support.hpp"

using namespace efgsim;

namespace {

// L = 1, EI = 1, EA = GA_s = 100: a cantilever along X, clamped at x = 0, with the scene's
// default solver settings (10 load steps, tolerance 1e-9) and the default penalty factor.
constexpr double kL = 1.0, kEI = 1.0, kEA = 100.0, kGA = 100.0;

Model cantilever(BoundaryMethod bm, int nodes, const LoadSpec& load) {
  ModelSpec spec;
  BeamSpec b = test::straightBeam("b", kL, 0.0, nodes, ShapeMethod::Efg, 2.5, {kEA, kGA, kEI});
  b.disc.boundary = bm;
  spec.beams.push_back(b);
  spec.supports.push_back({0, 0.0, {true, true, true}, "support.0", ""});
  spec.loads.push_back(load);
  spec.solver.linear = false;
  return Model::build(spec);
}

// Tip displacement (u, v) and rotation phi of the nonlinear static solution.
Eigen::Vector3d solvedTip(BoundaryMethod bm, int nodes, const LoadSpec& load) {
  const Model m = cantilever(bm, nodes, load);
  const StaticResult r = solveStatic(m);
  EXPECT_TRUE(r.converged) << r.message;
  return fieldAt(m.beams[0], r.d, kL);
}

constexpr BoundaryMethod kMethods[] = {BoundaryMethod::Modified, BoundaryMethod::Lagrange,
                                       BoundaryMethod::Penalty};
const char* name(BoundaryMethod bm) {
  return bm == BoundaryMethod::Modified   ? "modified"
         : bm == BoundaryMethod::Lagrange ? "lagrange"
                                          : "penalty";
}

}  // namespace

// Tip moment M = 2 pi EI / L: the exact Reissner solution is a full circle of radius
// R = EI / M = L / (2 pi), unstretched and unsheared; the tip comes back to the root (u = -L,
// v = 0) turned by phi = 2 pi. The linear-basis EFG converges as h^2 (see
// NonlinearStatics.TipMomentRollsTheBeamIntoACircle), so each halving of h must cut the error
// by at least 3 (4 asymptotically), and the error is below 0.5 (h/L)^2 (second order with a
// modest constant; 0.09 (h/L)^2 is measured).
TEST(BoundaryMethods, AllRollAFullCircleWithErrorFallingUnderRefinement) {
  LoadSpec load;
  load.at = kL;
  load.moment = 2.0 * std::numbers::pi * kEI / kL;
  const Eigen::Vector3d exact(-kL, 0.0, 2.0 * std::numbers::pi);
  for (BoundaryMethod bm : kMethods) {
    std::vector<double> errors;
    for (int n : {21, 41, 81}) {
      const Eigen::Vector3d t = solvedTip(bm, n, load);
      errors.push_back((t.head<2>() - exact.head<2>()).norm() / kL +
                       std::abs(t[2] - exact[2]) / exact[2]);
    }
    for (std::size_t k = 1; k < errors.size(); ++k)
      EXPECT_LT(errors[k], errors[k - 1] / 3.0)
          << name(bm) << ": errors " << errors[k - 1] << " then " << errors[k];
    const double h = kL / 80.0;
    EXPECT_LT(errors.back(), 0.5 * h * h / (kL * kL)) << name(bm);
  }
}

// The three methods solve the same nonlinear problem: N* and the multipliers restrict the
// trial space to the same subspace u^h(0) = 0 (docs/results/cantilever.md), so they agree to
// the Newton tolerance (1e-9 L); the penalty solution differs by the order of the largest
// stiffness over alpha, 1e-7 with the default alpha (10 times that is allowed).
TEST(BoundaryMethods, AgreeWithEachOtherOnTheRollUp) {
  LoadSpec load;
  load.at = kL;
  load.moment = 2.0 * std::numbers::pi * kEI / kL;
  for (int n : {21, 41, 81}) {
    const Eigen::Vector3d ref = solvedTip(BoundaryMethod::Modified, n, load);
    EXPECT_LT((solvedTip(BoundaryMethod::Lagrange, n, load) - ref).norm(), 1e-9 * kL) << n;
    EXPECT_LT((solvedTip(BoundaryMethod::Penalty, n, load) - ref).norm(), 1e-6 * kL) << n;
  }
}

// A small tip force P (P L^2 / EI = 1e-4, so the geometric nonlinearity changes the deflection
// by about 1e-9 relative) against the linear Timoshenko cantilever:
// v(L) = -(P L^3 / (3 EI) + P L / GA_s). The relative error must fall under refinement, as
// h^2, below 0.5 (h/L)^2 (0.04 (h/L)^2 is measured).
TEST(BoundaryMethods, SmallTipForceConvergesToTimoshenko) {
  LoadSpec load;
  load.at = kL;
  load.force = {0.0, -1e-4};
  const double exact = -(1e-4 * kL * kL * kL / (3.0 * kEI) + 1e-4 * kL / kGA);
  for (BoundaryMethod bm : kMethods) {
    std::vector<double> errors;
    for (int n : {21, 41, 81, 161})
      errors.push_back(std::abs(solvedTip(bm, n, load)[1] / exact - 1.0));
    for (std::size_t k = 1; k < errors.size(); ++k)
      EXPECT_LT(errors[k], errors[k - 1] / 3.0)
          << name(bm) << ": errors " << errors[k - 1] << " then " << errors[k];
    const double h = kL / 160.0;
    EXPECT_LT(errors.back(), 0.5 * h * h / (kL * kL)) << name(bm);
  }
}
