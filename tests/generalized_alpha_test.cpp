// The implicit integrator (engine/generalized_alpha.hpp) against independent references: the
// amplification matrix of Chung and Hulbert's method written out here from its defining
// equations (not from the engine's coefficients), RK4 at a small step, the closed forms of the
// spaghetti's centre of mass, and the linear beam's exact energy invariant.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>

#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "engine/snapshot.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

// Chung and Hulbert (1993), Eq. 2-4 and 17-18, on x'' + w^2 x = 0: with X = (x, h x', h^2 a),
//   (1 - am) a1 + am a0 = -w^2 ((1 - af) x1 + af x0),
//   x1 = x0 + h v0 + h^2 ((1/2 - b) a0 + b a1),  v1 = v0 + h ((1 - g) a0 + g a1),
// solved for X1 = A X0.
Eigen::Matrix3d amplificationMatrix(double rhoInf, double wh) {
  const double am = (2.0 * rhoInf - 1.0) / (rhoInf + 1.0), af = rhoInf / (rhoInf + 1.0);
  const double g = 0.5 - am + af, b = 0.25 * (1.0 - am + af) * (1.0 - am + af);
  const double W = wh * wh;
  // Rows: the three equations in (x, h v, h^2 a) at n+1 (left) and at n (right).
  Eigen::Matrix3d L, R;
  L << W * (1.0 - af), 0.0, 1.0 - am,  //
      1.0, 0.0, -b,                    //
      0.0, 1.0, -g;
  R << -W * af, 0.0, -am,  //
      1.0, 1.0, 0.5 - b,   //
      0.0, 1.0, 1.0 - g;
  return L.inverse() * R;
}

double spectralRadius(const Eigen::Matrix3d& A) {
  return test::spectralRadius(A);
}

// A clamped linear Timoshenko cantilever (solver.linear): its energy is the exact quadratic
// invariant 1/2 v'M v + 1/2 q'K q of the discrete model.
struct LinearCantilever {
  double L = 10.0, EA = 1e4, GA = 1e4, EI = 100.0, rhoA = 1.0, rhoI = 0.5;
  Model model(int nodes, double dt, double rhoInf) const {
    ModelSpec s;
    s.solver.kind = SolverKind::Dynamic;
    s.solver.linear = true;
    s.solver.integrator = SolverSpec::Integrator::GeneralizedAlpha;
    s.solver.rhoInf = rhoInf;
    s.solver.dt = dt;
    s.solver.tEnd = 1e9;
    // Newton to near round-off, and one step is one step (no halving).
    s.solver.tolerance = 1e-10;
    s.solver.stepHalvings = 0;
    BeamSpec b = test::straightBeam("b", L, 0.0, nodes, ShapeMethod::Efg, 2.5, {EA, GA, EI});
    b.rhoA = rhoA;
    b.rhoI = rhoI;
    s.beams.push_back(b);
    s.supports.push_back({0, 0.0, {true, true, true}, "support.0", ""});
    return Model::build(s);
  }
};

// The modes of (K, M) of a linear model at q = 0: K from the test's own assembly.
test::Modes modes(const Model& m, const Dynamics& dyn) {
  const Eigen::MatrixXd M = dyn.generalizedMass(Eigen::VectorXd::Zero(m.freeSize));
  return test::generalizedModes(test::freeStiffness(m), M);
}

// Runs `steps` steps of `sim` from s, calling at(s) after each.
template <class F>
void run(Simulator& sim, State& s, int steps, F at) {
  for (int k = 0; k < steps; ++k) {
    ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    at(s);
  }
}

}  // namespace

// On a linear model the step decouples into the modes of (K, M): in mode k's coordinates
// (x = phi' M q, h v, h^2 a) it is a linear map, measured here column by column from three
// single steps, and it is Chung and Hulbert's amplification matrix at omega_k h. So is its
// spectral radius, the decay per step of a free vibration.
TEST(GeneralizedAlpha, OneStepInAModeIsChungAndHulbertsAmplificationMatrix) {
  const LinearCantilever c;
  for (double rho : {0.0, 0.5, 0.9, 1.0}) {
    for (int mode : {0, 10, 25}) {
      const Model probe = c.model(21, 1.0, rho);
      const auto eig = modes(probe, Dynamics::build(probe));
      const Eigen::VectorXd phi = eig.vectors.col(mode);  // phi' M phi = 1
      const double omega = std::sqrt(eig.values[mode]);
      for (double wh : {0.3, 3.0, 1e3}) {
        const double h = wh / omega;
        const Model m = c.model(21, h, rho);
        const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(m));
        const Eigen::MatrixXd M = dyn->generalizedMass(Eigen::VectorXd::Zero(m.freeSize));
        Eigen::Matrix3d A;
        for (int col = 0; col < 3; ++col) {
          Simulator sim(dyn, m.solver);
          State s = dyn->initialState();
          const double amp = 1e-3;
          s.q = (col == 0 ? amp : 0.0) * phi;
          s.qdot = (col == 1 ? amp / h : 0.0) * phi;
          SimulatorMemo memo;
          sim.save(memo);
          memo.alphaAcc = (col == 2 ? amp / (h * h) : 0.0) * phi;
          memo.alphaT = 0.0;
          sim.restore(memo);
          ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
          sim.save(memo);
          A(0, col) = phi.dot(M * s.q) / amp;
          A(1, col) = h * phi.dot(M * s.qdot) / amp;
          A(2, col) = h * h * phi.dot(M * memo.alphaAcc) / amp;
        }
        const Eigen::Matrix3d expected = amplificationMatrix(rho, wh);
        EXPECT_LT((A - expected).cwiseAbs().maxCoeff(), 1e-7 * expected.cwiseAbs().maxCoeff())
            << "rho_inf " << rho << ", mode " << mode << ", omega h " << wh << "\nmeasured\n"
            << A << "\nexpected\n"
            << expected;
        EXPECT_NEAR(spectralRadius(A), spectralRadius(expected), 1e-7);
      }
    }
  }
}

namespace {

// The linear cantilever from a random state (all modes excited) at omega_max h = `whMax`;
// returns the mechanical energy after each of `steps` steps (E[0] at the start).
std::vector<double> linearEnergies(double rho, double whMax, int steps) {
  const LinearCantilever c;
  const Model probe = c.model(21, 1.0, rho);
  const auto eig = modes(probe, Dynamics::build(probe));
  const double h = whMax / std::sqrt(eig.values.maxCoeff());
  const Model m = c.model(21, h, rho);
  const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(m));
  Simulator sim(dyn, m.solver);
  State s = dyn->initialState();
  for (int i = 0; i < s.q.size(); ++i) {
    s.q[i] = 1e-3 * std::sin(1.3 * i + 0.2);
    s.qdot[i] = 1e-2 * std::cos(0.7 * i);
  }
  DynamicsWorkspace ws = dyn->workspace();
  std::vector<double> E{dyn->mechanicalEnergy(s.q, s.qdot, ws)};
  run(sim, s, steps, [&](const State& x) { E.push_back(dyn->mechanicalEnergy(x.q, x.qdot, ws)); });
  return E;
}

}  // namespace

// rho_inf = 1 is the trapezoidal rule: on a linear undamped model it conserves the quadratic
// energy exactly, so each step changes it by round-off only: that of the solve with the
// iteration matrix M + h^2/4 K, whose condition relative to M's is ~ (omega_max h)^2 / 4
// (bound: 16 eps max(1, (omega_max h)^2 / 4)), and without drift (a random walk over N steps).
TEST(GeneralizedAlpha, ConservesTheEnergyOfALinearModelToRoundOffForRhoOne) {
  const double eps = std::numeric_limits<double>::epsilon();
  for (double wh : {1.0, 1e3}) {
    const int steps = 200;
    const std::vector<double> E = linearEnergies(1.0, wh, steps);
    double worst = 0.0;
    for (std::size_t n = 1; n < E.size(); ++n)
      worst = std::max(worst, std::abs(E[n] - E[n - 1]) / E[0]);
    const double bound = 16.0 * eps * std::max(1.0, wh * wh / 4.0);
    EXPECT_LT(worst, bound) << "omega_max h = " << wh;
    EXPECT_LT(std::abs(E.back() - E[0]) / E[0], 2.0 * std::sqrt(steps) * bound);
  }
}

// Unconditional stability: at omega_max h = 1e3, from a state exciting every mode, the energy
// stays bounded for every rho_inf (after the first steps' velocity overshoot of the stiff
// modes, at most ~ (omega h)^2 times theirs), and rho_inf < 1 removes the stiff modes' energy
// at their spectral radius (rho_inf = 0 annihilates them in a few steps).
TEST(GeneralizedAlpha, IsUnconditionallyStableOnALinearBeamAtOmegaDt1e3) {
  for (double rho : {0.0, 0.5, 0.9, 1.0}) {
    const std::vector<double> E = linearEnergies(rho, 1e3, 1000);
    const double early = *std::max_element(E.begin(), E.begin() + 10);
    const double late = *std::max_element(E.begin() + 500, E.end());
    EXPECT_LE(late, early * (1.0 + 1e-9)) << "rho_inf " << rho;  // rho_inf = 1: equal
    EXPECT_LT(late, 1e3 * E[0]) << "rho_inf " << rho;
    if (rho < 1.0) {
      EXPECT_LT(E.back(), 0.5 * early) << "rho_inf " << rho;
    }
  }
}

namespace {

// The spaghetti's beam points at t under the paper's force and moment, ramped up linearly over
// [0, 1] (a jump at t = 0 excites modes up to omega_max = 407 rad/s, which no step near the
// implicit one's range resolves: their error does not converge until omega_max h << 1).
std::vector<Eigen::Vector2d> rampedSpaghetti(const std::vector<std::string>& sets, double t) {
  Scene scene = loadScene(test::scenepath("flying_spaghetti.toml"), sets);
  LoadHistory& history = scene.spec.loads.at(0).history;
  history.kind = LoadHistory::Kind::Table;
  history.t = {0.0, 1.0};
  history.f = {0.0, 1.0};
  const Model m = buildModel(scene);
  const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(m));
  SolverSpec spec = m.solver;
  spec.tEnd = t;
  Simulator sim(dyn, spec);
  State s = dyn->initialState();
  while (!sim.finished(s)) EXPECT_TRUE(sim.advance(s)) << sim.failure().message;
  const Snapshot snap = makeSnapshot(*dyn, s, 50);  // kept: the loop reads into it
  return snap.beams.at(0).centerline;
}

double largestDistance(const std::vector<Eigen::Vector2d>& a,
                       const std::vector<Eigen::Vector2d>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

}  // namespace

// Second order in dt for rho_inf < 1 on the nonlinear spaghetti (large rotations): the beam at
// t = 2 against RK4 at dt = 1e-4 (fourth order: its error is ~1e-12 here, RK4 at 1e-3 is
// within 4e-8), at dt = 1e-3, 5e-4, 2.5e-4.
TEST(GeneralizedAlpha, ConvergesAtSecondOrderInDt) {
  const auto ref = rampedSpaghetti({"solver.dt=1e-4"}, 2.0);
  for (const char* rho : {"0.5", "0.9"}) {
    std::vector<double> err;
    for (const char* dt : {"1e-3", "5e-4", "2.5e-4"})
      err.push_back(largestDistance(
          rampedSpaghetti(
              {"solver.integrator=generalized_alpha", std::string("solver.rho_inf=") + rho,
               std::string("solver.dt=") + dt, "solver.tolerance=1e-12"},
              2.0),
          ref));
    // rho_inf = 0.5 is at order 2 from dt = 1e-3 (2.02, 2.06); rho_inf = 0.9 approaches it
    // more slowly (1.78, then 1.83 from 5e-4 to 2.5e-4; the same with full Newton, so it is
    // the method's, not the tolerance's): the order rises towards 2 and does not pass it.
    const double coarse = std::log2(err[0] / err[1]), fine = std::log2(err[1] / err[2]);
    EXPECT_GT(coarse, 1.7) << "rho_inf " << rho << ": errors " << err[0] << ", " << err[1];
    EXPECT_GT(fine, std::string(rho) == "0.5" ? 1.9 : coarse)
        << "rho_inf " << rho << ": errors " << err[1] << ", " << err[2];
    EXPECT_LT(fine, 2.1) << "rho_inf " << rho << ": errors " << err[1] << ", " << err[2];
  }
}

// The spaghetti's centre of mass moves as a particle of mass rhoA L = 10 under F = (8, 0) for
// t <= 2.5, then uniformly (the internal forces sum to zero). Generalized-alpha integrates a
// constant acceleration exactly, and restarts at the pulse's end, so the centre of mass and
// the linear momentum follow the closed form to round-off even at dt = 1e-2. The angular
// momentum after the pulse is conserved to the truncation error only: second order.
TEST(GeneralizedAlpha, SpaghettiCentreOfMassAndMomentaFollowTheClosedForm) {
  std::vector<double> hDrift;
  for (const char* dt : {"1e-2", "5e-3"}) {
    const Model m = buildModel(
        loadScene(test::scenepath("flying_spaghetti.toml"),
                  {"solver.integrator=generalized_alpha", std::string("solver.dt=") + dt}));
    const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(m));
    SolverSpec spec = m.solver;
    spec.tEnd = 5.0;
    Simulator sim(dyn, spec);
    State s = dyn->initialState();
    const double mass = 10.0, F = 8.0, tau = 2.5;
    double comErr = 0.0, pErr = 0.0, H0 = NAN, hMax = 0.0;
    while (!sim.finished(s)) {
      ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
      const Observables o = observe(*dyn, s);
      const double t = s.t;
      const double x = t <= tau ? 3.0 + F * t * t / (2 * mass)
                                : 3.0 + F * tau * tau / (2 * mass) + F * tau / mass * (t - tau);
      comErr = std::max({comErr, std::abs(o.beams[0].centreOfMass.x() - x),
                         std::abs(o.beams[0].centreOfMass.y() - 4.0)});
      pErr = std::max(
          {pErr, std::abs(o.momentum.x() - F * std::min(t, tau)), std::abs(o.momentum.y())});
      if (t < tau) continue;
      if (std::isnan(H0)) H0 = o.angularMomentum;
      hMax = std::max(hMax, std::abs(o.angularMomentum - H0) / std::abs(H0));
    }
    EXPECT_LT(comErr, 1e-11) << "dt " << dt;  // positions ~10
    EXPECT_LT(pErr, 1e-11) << "dt " << dt;    // momentum ~20
    hDrift.push_back(hMax);
  }
  EXPECT_GT(hDrift[0], 0.0);
  const double order = std::log2(hDrift[0] / hDrift[1]);
  EXPECT_GT(order, 1.7) << "angular momentum drift " << hDrift[0] << ", " << hDrift[1];
}

// The translational joint is eliminated (Eq. 26 holds by construction of d(q)): its residual
// stays at round-off through the implicit steps, contacts with the end stop included.
TEST(GeneralizedAlpha, TheJointResidualStaysAtRoundOff) {
  const Model m =
      buildModel(loadScene(test::scenepath("translational_joint.toml"),
                           {"solver.integrator=generalized_alpha", "solver.dt=2.5e-4"}));
  const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(m));
  SolverSpec spec = m.solver;
  spec.tEnd = 1.5;  // the first contacts are at 1.35 to 1.47
  Simulator sim(dyn, spec);
  State s = dyn->initialState();
  double worst = 0.0;
  while (!sim.finished(s)) {
    ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    if (s.step % 25 == 0) worst = std::max(worst, dyn->jointResidual(0, s.q));
  }
  EXPECT_LT(worst, 1e-12 * 20.0);  // the rail is 20 long
  EXPECT_GE(sim.contacts().size(), 2u);
}

// A Newton that does not converge within solver.max_iterations (and no halving allowed) fails
// the run where it happened: the time the step was to reach, the iteration, the errors, half
// the step to try; the state is the last good one.
TEST(GeneralizedAlpha, ANewtonFailureIsReportedWithItsLocation) {
  const Model m = buildModel(loadScene(test::scenepath("flying_spaghetti.toml"),
                                       {"solver.integrator=generalized_alpha", "solver.dt=1e-2",
                                        "solver.max_iterations=1", "solver.step_halvings=0"}));
  const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(m));
  Simulator sim(dyn, m.solver);
  State s = dyn->initialState();
  bool failed = false;
  for (int k = 0; k < 200 && !failed; ++k) failed = !sim.advance(s);
  ASSERT_TRUE(failed) << "one iteration cannot solve the spaghetti's large rotations";
  const StepFailure& f = sim.failure();
  EXPECT_EQ(f.t, s.t);
  EXPECT_EQ(f.suggestedDt, 5e-3);
  const std::string& msg = f.message;
  EXPECT_NE(msg.find("Newton did not converge in the step to t = "), std::string::npos) << msg;
  EXPECT_NE(msg.find("(iteration 1: residual "), std::string::npos) << msg;
  EXPECT_NE(msg.find("try solver.dt = 0.005"), std::string::npos) << msg;
  EXPECT_NE(msg.find("solver.max_iterations = 1"), std::string::npos) << msg;
}

// The same Newton, allowed to halve a failing step: the run completes, the steps that needed
// it are counted, and every step still ends on the dt grid.
TEST(GeneralizedAlpha, AFailingStepIsHalvedAndTheRunGoesOn) {
  const Model m = buildModel(
      loadScene(test::scenepath("flying_spaghetti.toml"),
                {"solver.integrator=generalized_alpha", "solver.dt=1e-2", "solver.max_iterations=1",
                 "solver.step_halvings=8", "solver.t_end=1"}));
  const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(m));
  Simulator sim(dyn, m.solver);
  State s = dyn->initialState();
  while (!sim.finished(s)) {
    ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    EXPECT_NEAR(s.t, 1e-2 * static_cast<double>(s.step), 1e-12);
  }
  EXPECT_GT(sim.newtonCounts().halvings, 0);
  EXPECT_EQ(s.step, 100);
}

namespace {

double sliderCrankKinetic(const std::vector<std::string>& sets, double t) {
  const Model m = buildModel(loadScene(test::scenepath("slider_crank.toml"), sets));
  const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(m));
  SolverSpec spec = m.solver;
  spec.tEnd = t;
  Simulator sim(dyn, spec);
  State s = dyn->initialState();
  while (!sim.finished(s)) EXPECT_TRUE(sim.advance(s)) << sim.failure().message;
  return dyn->kineticEnergy(s.q, s.qdot);
}

}  // namespace

// A driven mechanism (the slider-crank: a drive, a pin, a translational joint) converges to
// RK4's answer as dt falls, at second order. A Newton tolerance on the displacement alone made
// it diverge from it (the velocity error per step ~ tol L / h): E_kin at t = 3 went 147, 140,
// 128 at dt = 4e-4, 1e-4, 2.5e-5 against RK4's 137.8.
TEST(GeneralizedAlpha, ADrivenMechanismConvergesToRk4) {
  const double t = 0.5;                          // in the drive's ramp and beyond it
  const double ref = sliderCrankKinetic({}, t);  // RK4 at the scene's dt = 4e-4
  std::vector<double> err;
  for (const char* dt : {"2e-4", "1e-4"})
    err.push_back(
        std::abs(sliderCrankKinetic(
                     {"solver.integrator=generalized_alpha", std::string("solver.dt=") + dt}, t) -
                 ref) /
        ref);
  EXPECT_GT(std::log2(err[0] / err[1]), 1.7) << err[0] << ", " << err[1];
  EXPECT_LT(std::log2(err[0] / err[1]), 2.3) << err[0] << ", " << err[1];
  EXPECT_LT(err[1], 1e-3);
}
