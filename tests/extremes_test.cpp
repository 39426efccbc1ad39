// Discretisations and motions at the extremes: support radii at both ends of their range, a
// beam of slenderness L/H = 1000, many full turns, 2000 nodes in one beam.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "engine/mls_shape.hpp"
#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "engine/static_solver.hpp"
#include "engine/strain_energy.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

const std::string kCant = "beam.cantilever.";
const std::string kDisc = "beam.cantilever.discretization.";

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Tip (u, v, phi) of scenes/cantilever.toml (L = 1000, 11 nodes, p = 1) with overrides.
Eigen::Vector3d cantileverTip(const std::vector<std::string>& sets) {
  const Model m = buildModel(loadScene(test::scenepath("cantilever.toml"), sets));
  const StaticResult r = solveStatic(m);
  EXPECT_TRUE(r.converged) << r.message;
  return fieldAt(m.beams[0], r.d, m.beams[0].length);
}

// The paper's cantilever made slender: H = 1 instead of 10 (L/H = 1000), so EA = E B H,
// GA = G B H, EI = E B H^3 / 12 with E = 2e6, G = 1e6, B = 1.2. w_ex = p L^4 / (8 EI) = 625000;
// the shear term p L^2 / (2 GA) adds 7e-7 of it.
const std::vector<std::string> kSlender{kCant + "EA=2.4e6", kCant + "GA=1.2e6", kCant + "EI=2e5"};
constexpr double kSlenderWex = 625000.0;

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::vector<std::string> regular(int nodes, double supportFactor) {
  return {kDisc + "nodes=" + std::to_string(nodes), kDisc + "cells=" + std::to_string(nodes - 1),
          kDisc + "support=" + num(supportFactor * 1000.0 / (nodes - 1))};
}

}  // namespace

// A support radius at the node spacing h leaves A(x) singular at the nodes (one node inside):
// refused, naming the key, at r = h and just below. Barely above it, r = h (1 + 1e-12), is
// accepted and well defined: every Gauss point (0.113 h from a cell end) then sees only its
// cell's two nodes, and a two-node linear MLS fit is the linear interpolant whatever the
// weights. So the beam is exactly linear FEM with full (3-point) integration -- the
// cantilever agrees with it to round-off, and locks as it does (w / w_ex = 0.0197, Fig. 6 at
// r/L -> 0.1). Linear reproduction holds everywhere; that of N' only to 1e-8..3e-8 near the
// nodes, where A(x) is nearly singular (a neighbour's weight is 4 ((r - h)/r)^3 at a node),
// against 1e-14 at r = 1.1 h.
TEST(Extremes, SupportRadiusBarelyAboveTheSpacingWorksAndAtItIsRefused) {
  for (double r : {100.0, 100.0 * (1.0 - 1e-12)}) {
    try {
      cantileverTip({kDisc + "support=" + num(r)});
      ADD_FAILURE() << "r = " << r << " accepted";
    } catch (const SceneError& e) {
      EXPECT_EQ(e.key, kDisc + "support");
      EXPECT_NE(e.message.find("singular"), std::string::npos) << e.what();
    }
  }
  const double r = 100.0 * (1.0 + 1e-12);
  const Eigen::Vector3d efg = cantileverTip({kDisc + "support=" + num(r)});
  const Eigen::Vector3d fem = cantileverTip({kDisc + "method=fem", kDisc + "reduced_gauss=3"});
  EXPECT_NEAR(efg[1], fem[1], 1e-9 * std::abs(fem[1]));
  EXPECT_NEAR(efg[2], fem[2], 1e-9 * std::abs(fem[2]));
  EXPECT_LT(-efg[1] / 625.0, 0.02) << "linear elements with full integration lock";
  const std::vector<double> nodes = MlsShape::regularNodes(11, 1000.0);
  const MlsShape shape(nodes, r);
  ShapeEval e;
  double worstN = 0.0, worstDN = 0.0;
  for (int k = 0; k <= 20000; ++k) {
    const double x = 1000.0 * k / 20000;
    shape.evaluate(x, e);
    double n0 = 0, n1 = 0, d0 = 0, d1 = 0;
    for (std::size_t i = 0; i < e.size(); ++i) {
      n0 += e.N[i];
      n1 += e.N[i] * nodes[e.index[i]];
      d0 += e.dN[i];
      d1 += e.dN[i] * nodes[e.index[i]];
    }
    worstN = std::max({worstN, std::abs(n0 - 1.0), std::abs(n1 - x) / 1000.0});
    worstDN = std::max({worstDN, std::abs(d0) * 100.0, std::abs(d1 - 1.0)});
  }
  EXPECT_LT(worstN, 1e-12);
  EXPECT_LT(worstDN, 1e-6);
}

// A support covering the whole beam (r from 1.5 L to the largest allowed, 4 L): every Gauss
// point sees all 11 nodes and the mass matrix is full. It works: the cantilever's tip is
// within 4 % of Timoshenko (measured 0.08 % at 1.5 L, 1.5 % at 2 L, 3.2 % at 4 L: the weights
// flatten as r grows and MLS tends to a single linear fit, which cannot bend, hence the cap),
// and the flying spaghetti with r = 1.5 L keeps the laws of a free body: its momentum is the
// impulse of the load to round-off (partition of unity: the internal forces sum to zero),
// and after the pulse the energy is conserved.
TEST(Extremes, SupportCoveringTheWholeBeamWorks) {
  const double wTim = 625.0 + 1000.0 * 1000.0 / (2.0 * 1.2e7);
  for (double ratio : {1.5, 2.0, 4.0}) {
    const Scene scene =
        loadScene(test::scenepath("cantilever.toml"), {kDisc + "support=" + num(ratio * 1000.0)});
    const Model m = buildModel(scene);
    EXPECT_EQ(m.beams[0].shape->maxSupport(), 11u);
    const double w = -cantileverTip({kDisc + "support=" + num(ratio * 1000.0)})[1];
    EXPECT_NEAR(w / wTim, 1.0, 0.04) << "r = " << ratio << " L";
  }
  const Scene scene = loadScene(test::scenepath("flying_spaghetti.toml"),
                                {"beam.spaghetti.discretization.support=15", "solver.t_end=4"});
  const Model m = buildModel(scene);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
  const Dynamics& dyn = *dynamics;
  // u of the first node couples with u of the last (the mass couples like components only)
  EXPECT_EQ(dyn.massHalfBandwidth(), 30);
  Simulator sim(dynamics, m.solver);
  State s = dyn.initialState();
  double e0 = NAN, drift = 0.0, worstP = 0.0;
  while (!sim.finished(s)) {
    ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    const Observables o = observe(dyn, s);
    const double impulse = 8.0 * std::min(s.t, 2.5);  // F_x = 8 for 0 <= t <= 2.5
    worstP = std::max({worstP, std::abs(o.momentum.x() - impulse), std::abs(o.momentum.y())});
    if (s.t <= 2.5) continue;
    if (std::isnan(e0)) e0 = o.kinetic + o.strain;
    drift = std::max(drift, std::abs(o.kinetic + o.strain - e0) / e0);
  }
  EXPECT_LT(worstP, 1e-10);  // measured 8e-12 of an impulse of 20
  EXPECT_LT(drift, 1e-6);    // measured 1.4e-7
}

// L/H = 1000 in statics: EFG with the paper's full integration locks in shear, much more than
// at L/H = 100. The paper's discretisation (11 nodes, r = L/2) gives w / w_ex = 0.467 (0.981
// at L/H = 100), r = 2.5 h 0.048; refining recedes the locking as h^2 once h is small (2.5 h:
// 0.438 at 41 nodes, 0.926 at 161, 0.995 at 641). One-point integration of the axial and
// shear terms (reduced_gauss = 1) removes it: 1.0014 at 11 nodes, converging as h^2 from
// above. (docs/stability.md, "Slender beams".)
TEST(Extremes, SlenderBeamLocksInStaticsUnlessShearIsUnderintegrated) {
  auto ratio = [](const std::vector<std::string>& sets) {
    return -cantileverTip(with(kSlender, sets))[1] / kSlenderWex;
  };
  EXPECT_NEAR(ratio({}), 0.467, 0.002);
  EXPECT_NEAR(-cantileverTip({})[1] / 625.0, 0.981, 0.002) << "L/H = 100 for comparison";
  const double r11 = ratio(regular(11, 2.5)), r41 = ratio(regular(41, 2.5)),
               r161 = ratio(regular(161, 2.5));
  EXPECT_LT(r11, 0.05);
  EXPECT_NEAR(r41, 0.438, 0.002);
  EXPECT_NEAR(r161, 0.926, 0.002);
  const double e1 = ratio(with(regular(11, 2.5), {kDisc + "reduced_gauss=1"})) - 1.0;
  const double e2 = ratio(with(regular(21, 2.5), {kDisc + "reduced_gauss=1"})) - 1.0;
  EXPECT_GT(e1, 0.0);
  EXPECT_LT(e1, 2e-3);
  EXPECT_NEAR(e2 / e1, 0.25, 0.03) << "h^2";
}

namespace {

// A simply supported beam L = 1000 with the section of the slender cantilever (rho = 1:
// rhoA = A, rhoI = I) and its first bending frequency against the Timoshenko closed form
// (k = pi / L): (GA k^2 - rhoA w^2)(EI k^2 + GA - rhoI w^2) = GA^2 k^2, lower root.
struct SlenderSpan {
  double L = 1000.0, A = 1.2, I = 0.1, E = 2e6, G = 1e6;
  ModelSpec spec(int nodes, int reducedGauss) const {
    ModelSpec s;
    s.solver.kind = SolverKind::Dynamic;
    BeamSpec b =
        test::straightBeam("b", L, 0.0, nodes, ShapeMethod::Efg, 2.5, {E * A, G * A, E * I});
    b.rhoA = A;
    b.rhoI = I;
    b.disc.reducedGauss = reducedGauss;
    s.beams.push_back(b);
    s.supports.push_back({0, 0.0, {true, true, false}, "support.0", ""});
    s.supports.push_back({0, L, {false, true, false}, "support.1", ""});
    return s;
  }
  double timoshenko() const {
    const double k = std::numbers::pi / L, GA = G * A, EI = E * I, rA = A, rI = I;
    const double B = rA * (EI * k * k + GA) + rI * GA * k * k;
    return std::sqrt((B - std::sqrt(B * B - 4.0 * rA * rI * GA * EI * std::pow(k, 4))) /
                     (2.0 * rA * rI));
  }
};

// Lowest nonzero frequency of K0 x = w^2 M x on the free unknowns (the model's own matrices).
double firstFrequency(const Model& m, const Dynamics& dyn) {
  const Eigen::MatrixXd K = test::freeStiffness(m);
  const Eigen::VectorXd w2 =
      test::generalizedEigenvalues(K, dyn.generalizedMass(Eigen::VectorXd::Zero(m.freeSize)));
  for (int k = 0; k < w2.size(); ++k)
    if (w2[k] > 1e-12) return std::sqrt(w2[k]);
  return NAN;
}

}  // namespace

// L/H = 1000 in dynamics. The locking stiffens the first bending mode (11 nodes, r = 2.5 h:
// 5.07 times the Timoshenko frequency with full integration, 1.0022 with reduced_gauss = 1).
// The highest frequency (rotary inertia against shear, sqrt(GA / rhoI)) is 9e5 times the
// first, so the stable RK4 step is 1/(3e6) of its period: an explicit run of one bending
// period takes about 3 million steps, which is why this test measures the frequency from the
// model's matrices and runs only 3000 steps in time. Those run at dt = "auto" and the energy
// of a kick does not grow (the estimate holds for the stiff system).
TEST(Extremes, SlenderBeamInDynamics) {
  const SlenderSpan p;
  const double wT = p.timoshenko();
  for (auto [reduced, expected, tol] :
       {std::tuple{0, 5.070, 0.005}, std::tuple{1, 1.0022, 0.0005}}) {
    const Model m = Model::build(p.spec(11, reduced));
    const Dynamics dyn = Dynamics::build(m);
    EXPECT_NEAR(firstFrequency(m, dyn) / wT, expected, tol) << "reduced_gauss = " << reduced;
  }
  ModelSpec spec = p.spec(11, 1);
  spec.solver.autoDt = true;
  const Model m = Model::build(spec);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
  const Dynamics& dyn = *dynamics;
  const double w1 = firstFrequency(m, dyn);
  Simulator sim(dynamics, m.solver);
  const double stepsPerPeriod = 2.0 * std::numbers::pi / w1 / sim.dt();
  EXPECT_GT(stepsPerPeriod, 2e6);
  State s = dyn.initialState();
  s.qdot[m.freeIndex[3 * 5 + 1]] = 1e-3;  // v of the middle node
  const double e0 = dyn.kineticEnergy(s.q, s.qdot);
  for (int k = 0; k < 3000; ++k) ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
  EXPECT_LE(dyn.kineticEnergy(s.q, s.qdot) + dyn.potentialEnergy(s.q), e0 * (1.0 + 1e-9));
}

namespace {

// A free beam (L = 10, the flying spaghetti's section) spinning rigidly at omega about its
// centre, first turned through theta0 (psi = theta0 on every node), run for `turns` turns at
// dt = "auto".
struct Spin {
  Model model;
  std::shared_ptr<const Dynamics> dyn;
  State end;
  double maxJump = 0.0, energyDrift = 0.0, momentumDrift = 0.0, dt = 0.0;
};

std::unique_ptr<Spin> spin(double omega, double theta0, double turns) {
  auto r = std::make_unique<Spin>();
  ModelSpec spec;
  spec.solver.kind = SolverKind::Dynamic;
  spec.solver.autoDt = true;
  spec.solver.tEnd = turns * 2.0 * std::numbers::pi / omega;
  BeamSpec b = test::straightBeam("b", 10.0, 0.0, 11, ShapeMethod::Efg, 2.5, {1e4, 1e4, 100.0});
  b.rhoA = 1.0;
  b.rhoI = 10.0;
  spec.beams.push_back(b);
  r->model = Model::build(spec);
  r->dyn = std::make_shared<const Dynamics>(Dynamics::build(r->model));
  const Beam& beam = r->model.beams[0];
  State s = r->dyn->initialState();
  const Eigen::Vector2d c(5.0, 0.0);
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(theta0).toRotationMatrix();
  for (int i = 0; i < beam.nodes(); ++i) {
    const Eigen::Vector2d X = beam.reference(beam.shape->parameterPoint(i));
    const Eigen::Vector2d x = c + R * (X - c);
    s.q.segment<2>(3 * i) = x - X;
    s.q[3 * i + 2] = theta0;
    s.qdot.segment<2>(3 * i) = omega * Eigen::Vector2d(-(x - c).y(), (x - c).x());
    s.qdot[3 * i + 2] = omega;
  }
  Simulator sim(r->dyn, r->model.solver);
  r->dt = sim.dt();
  const Observables o0 = observe(*r->dyn, s);
  double psi = s.q[2];
  while (!sim.finished(s)) {
    if (!sim.advance(s)) {
      ADD_FAILURE() << sim.failure().message;
      break;
    }
    const Observables o = observe(*r->dyn, s);
    r->energyDrift =
        std::max(r->energyDrift, std::abs(o.kinetic + o.strain - o0.kinetic) / o0.kinetic);
    r->momentumDrift =
        std::max(r->momentumDrift, std::abs(o.angularMomentum / o0.angularMomentum - 1.0));
    r->maxJump = std::max(r->maxJump, std::abs(s.q[2] - psi));
    psi = s.q[2];
  }
  r->end = s;
  return r;
}

}  // namespace

// Several full turns of a free beam (three, at omega = 1, 3934 steps of dt = "auto"). The
// rotation psi is a plain coordinate, never wrapped: it grows continuously past 6 pi (each
// step adds omega dt, within the 0.3 % of the elastic motion), and the spin slows physically
// by 0.09 % (the centrifugal stretch raises the moment of inertia). Energy and angular
// momentum are conserved (measured 5.6e-7 and 1.8e-9). The motion does not depend on the
// turns accumulated: the same beam started after 5 or 1000 turns (psi = 10 pi, 2000 pi)
// moves identically, to 3e-13 and 3e-11 (sin and cos of the larger angles keep 16 digits
// of a number 10^3 times larger).
TEST(Extremes, SeveralFullTurnsOfAFreeBeamLoseNoAccuracy) {
  const double omega = 1.0, twoPi = 2.0 * std::numbers::pi;
  const auto a = spin(omega, 0.0, 3.0);
  const int mid = 3 * 5, tip = 3 * 10;
  const double turned = a->end.q[mid + 2] / twoPi;
  EXPECT_GT(turned, 2.99);
  EXPECT_LT(turned, 3.0);
  EXPECT_LT(a->maxJump, 1.01 * omega * a->dt);
  EXPECT_LT(a->energyDrift, 2e-6);
  EXPECT_LT(a->momentumDrift, 1e-8);
  // measured differences 2.6e-13 and 3.1e-11 (psi, u and v of the middle node and the tip)
  for (auto [turns, tol] : {std::pair{5.0, 1e-12}, std::pair{1000.0, 1e-10}}) {
    const auto b = spin(omega, turns * twoPi, 3.0);
    const double theta0 = turns * twoPi;
    for (int k : {mid, tip}) {
      EXPECT_NEAR(b->end.q[k + 2] - theta0, a->end.q[k + 2], tol) << turns << " turns";
      // positions: u, v of the turned start are R(theta0) X - X, zero up to round-off
      EXPECT_NEAR(b->end.q[k], a->end.q[k], tol) << turns << " turns";
      EXPECT_NEAR(b->end.q[k + 1], a->end.q[k + 1], tol) << turns << " turns";
    }
  }
}

// 2001 nodes in one beam (6003 unknowns, r = 2.5 h). Statics: the cantilever's tip is within
// 1e-5 of Timoshenko (measured 5e-6). Dynamics: the flying spaghetti at 2001 nodes, whose
// highest frequency (8.0e4, 196 times that of 11 nodes: it grows as 1/h) sets dt = "auto" =
// 2.5e-5; 40 steps keep the free body's momentum law to round-off (P_x = F t while the force
// acts) and the energy balance, so the banded mass factor and the step scale without loss.
TEST(Extremes, TwoThousandNodesInOneBeam) {
  const double wTim = 625.0 + 1000.0 * 1000.0 / (2.0 * 1.2e7);
  const double w = -cantileverTip(regular(2001, 2.5))[1];
  EXPECT_NEAR(w / wTim, 1.0, 1e-5);
  const std::string k = "beam.spaghetti.discretization.";
  const Scene scene = loadScene(test::scenepath("flying_spaghetti.toml"),
                                {k + "nodes=2001", k + "cells=2000", k + "support=0.0125",
                                 "solver.dt=auto", "solver.t_end=1e-3"});
  const Model m = buildModel(scene);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
  const Dynamics& dyn = *dynamics;
  ASSERT_EQ(dyn.size(), 6003);
  Simulator sim(dynamics, m.solver);
  EXPECT_NEAR(sim.initialLimit().omegaMax, 79982.0, 10.0);
  EXPECT_NEAR(sim.dt(), 2.475e-5, 1e-8);
  State s = dyn.initialState();
  while (!sim.finished(s)) ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
  EXPECT_EQ(s.step, 41);
  const Observables o = observe(dyn, s);
  EXPECT_NEAR(o.momentum.x(), 8.0 * s.t, 1e-13);
  EXPECT_NEAR(o.momentum.y(), 0.0, 1e-13);
  EXPECT_LT(std::abs(o.total()), 1e-4 * std::abs(o.work));  // measured 2e-5
}
