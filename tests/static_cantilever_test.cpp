#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/static_solver.hpp"
#include "engine/strain_energy.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

// Paper Sec. 6.1: EI = 2e8, G A_s = 1.2e7, L = 1000, p = 1.
constexpr double kL = 1000.0, kEI = 2e8, kGA = 1.2e7;
constexpr double kWex = 625.0;                          // p L^4 / (8 EI)
constexpr double kWtim = kWex + kL * kL / (2.0 * kGA);  // + p L^2 / (2 G A_s)
constexpr double kPhiTip = kL * kL * kL / (6.0 * kEI);  // p L^3 / (6 EI)

Eigen::Vector3d tip(const std::vector<std::string>& sets) {
  const Scene scene = loadScene(test::scenepath("cantilever.toml"), sets);
  const Model m = buildModel(scene);
  const StaticResult r = solveStatic(m);
  EXPECT_TRUE(r.converged) << r.message;
  return fieldAt(m.beams[0], r.d, m.beams[0].length);
}

std::vector<std::string> refine(int nodes, double supportFactor, const std::string& method) {
  const double h = kL / (nodes - 1);
  const std::string b = "beam.cantilever.discretization.";
  return {b + "nodes=" + std::to_string(nodes), b + "cells=" + std::to_string(nodes - 1),
          b + "support=" + std::to_string(supportFactor * h), b + "method=" + method};
}

}  // namespace

// EFG (modified shape function, r = 2.5 h) converges to the Timoshenko tip deflection.
TEST(Cantilever, EfgTipDeflectionConvergesToTimoshenko) {
  double previous = 1.0;
  for (int n : {21, 41, 81, 161}) {
    const double w = -tip(refine(n, 2.5, "efg"))[1];
    const double err = std::abs(w - kWtim) / kWtim;
    EXPECT_LT(err, 0.5 * previous) << "n = " << n << ", w = " << w;
    previous = err;
  }
  EXPECT_LT(previous, 1e-3);
}

// FEM with one-point reduced integration of axial and shear terms: the nodal deflection of the
// uniformly loaded Timoshenko cantilever is exact, and the tip rotation converges as h^2.
TEST(Cantilever, FemTipConvergesToTimoshenko) {
  std::vector<double> errors;
  for (int n : {11, 21, 41, 81}) {
    const Eigen::Vector3d t = tip(refine(n, 2.5, "fem"));
    EXPECT_NEAR(-t[1], kWtim, 1e-9 * kWtim) << "n = " << n;
    errors.push_back(std::abs(-t[2] - kPhiTip));
  }
  for (std::size_t k = 1; k < errors.size(); ++k)
    EXPECT_NEAR(errors[k] / errors[k - 1], 0.25, 0.01) << "second order in h";
}

// Full integration of the shear term locks the slender (L/H = 100) linear elements.
TEST(Cantilever, FemWithFullIntegrationLocks) {
  auto sets = refine(11, 2.5, "fem");
  sets.push_back("beam.cantilever.discretization.reduced_gauss=2");
  const double w = -tip(sets)[1];
  EXPECT_LT(w / kWex, 0.1);
}

// Modified shape function and Lagrange multipliers constrain the same subspace
// {u^h : u^h(0) = 0}, so the Galerkin solutions agree to round-off; the penalty solution
// tends to them as 1/alpha.
TEST(Cantilever, BoundaryMethodsAgree) {
  const std::string b = "beam.cantilever.discretization.";
  for (double r : {150.0, 300.0, 700.0}) {
    const std::string sr = b + "support=" + std::to_string(r);
    const double wm = tip({sr, b + "boundary=modified"})[1];
    const double wl = tip({sr, b + "boundary=lagrange"})[1];
    EXPECT_NEAR(wl, wm, 1e-8 * std::abs(wm)) << "r = " << r;
    const double e1 = std::abs(tip({sr, b + "boundary=penalty", b + "penalty=1e9"})[1] - wm);
    const double e2 = std::abs(tip({sr, b + "boundary=penalty", b + "penalty=1e11"})[1] - wm);
    EXPECT_GT(e1, 0.0);
    EXPECT_NEAR(e2 / e1, 1e-2, 2e-3) << "r = " << r;
  }
}

namespace {

// An inclined bar (angle 0.6) clamped at x = 0 with an axial end force F. The exact solution,
// u = F x / EA along the axis, is linear. Returns the largest error of u, v along the bar
// relative to the tip displacement, and checks the rotation stays zero.
double patchError(ShapeMethod method, BoundaryMethod bm, bool linear, double jitter,
                  double supportFactor, int gauss, int cellsPerNode = 1) {
  const double L = 7.0, angle = 0.6, F = 250.0;
  const Section sec{1e4, 4e3, 50.0};
  const int n = 10;
  ModelSpec spec;
  spec.solver.linear = linear;
  spec.solver.loadSteps = 1;
  spec.solver.tolerance = 1e-13;
  BeamSpec b = test::straightBeam("bar", L, angle, n, method, supportFactor, sec);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double h = L / (n - 1);
  for (int i = 1; i + 1 < n; ++i) b.disc.nodes[i] += jitter * u(rng) * h;
  b.disc.cells = test::regularPoints(cellsPerNode * (n - 1) + 1, L);
  b.disc.gauss = gauss;
  b.disc.boundary = bm;
  b.disc.penalty = 1e13;
  spec.beams.push_back(b);
  spec.supports.push_back({0, 0.0, {true, true, true}, "support.0", ""});
  LoadSpec l;
  l.at = L;
  l.force = F * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  spec.loads.push_back(l);
  const Model m = Model::build(spec);
  const StaticResult r = solveStatic(m);
  EXPECT_TRUE(r.converged) << r.message;
  const double eps = F / sec.EA;
  double err = 0.0;
  for (int k = 0; k <= 50; ++k) {
    const double x = L * k / 50;
    const Eigen::Vector3d f = fieldAt(m.beams[0], r.d, x);
    err = std::max({err, std::abs(f[0] - eps * x * std::cos(angle)),
                    std::abs(f[1] - eps * x * std::sin(angle)), std::abs(f[2]) * L});
  }
  return err / (eps * L);
}

}  // namespace

// Constant-strain patch test, passed to round-off where the quadrature integrates the shape
// function derivatives exactly (to round-off, cond(K) eps ~ 1e-12): FEM on irregular nodes
// (piecewise constant N'), and EFG on regular nodes with r = 1.5 h and cells on the nodes. Linear
// and geometrically nonlinear.
TEST(PatchTest, ConstantAxialStrainIsExactWhereQuadratureIsExact) {
  for (bool linear : {true, false}) {
    EXPECT_LT(patchError(ShapeMethod::Fem, BoundaryMethod::Modified, linear, 0.3, 0, 1), 1e-11);
    for (auto bm : {BoundaryMethod::Modified, BoundaryMethod::Lagrange})
      EXPECT_LT(patchError(ShapeMethod::Efg, bm, linear, 0.0, 1.5, 3), 1e-11) << int(bm);
    // The penalty method meets the constraint only to O(EA / (alpha h)).
    EXPECT_LT(patchError(ShapeMethod::Efg, BoundaryMethod::Penalty, linear, 0.0, 1.5, 3), 1e-8);
  }
}

// MLS shape functions are rational, so Gauss quadrature does not integrate N' exactly and EFG
// passes the patch test only up to the integration error (Dolbow and Belytschko, 1999). The
// error vanishes as the quadrature is refined: more points per cell, or more cells.
TEST(PatchTest, EfgPatchErrorIsQuadratureErrorAndVanishesWithRefinement) {
  const auto bm = BoundaryMethod::Modified;
  const double g3 = patchError(ShapeMethod::Efg, bm, true, 0.3, 2.2, 3);
  const double g7 = patchError(ShapeMethod::Efg, bm, true, 0.3, 2.2, 7);
  const double g7fine = patchError(ShapeMethod::Efg, bm, true, 0.3, 2.2, 7, 8);
  EXPECT_LT(g3, 2e-3);
  EXPECT_LT(g7, 0.1 * g3);
  EXPECT_LT(g7fine, 1e-3 * g3);
  // geometrically nonlinear: the same integration error, nothing more
  EXPECT_NEAR(patchError(ShapeMethod::Efg, bm, false, 0.3, 2.2, 7, 8), g7fine, 1e-3 * g3);
}
