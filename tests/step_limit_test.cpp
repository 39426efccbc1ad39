#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>

#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "engine/step_limit.hpp"
#include "engine/strain_energy.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

double rk4Gain(double y) {  // |R(iy)| of classical RK4
  const std::complex<double> z(0.0, y);
  return std::abs(1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0);
}

// A simply supported EFG beam (pin at 0, roller at L) for free vibration.
ModelSpec simplySupported(int nodes) {
  ModelSpec s;
  s.solver.kind = SolverKind::Dynamic;
  BeamSpec b = test::straightBeam("b", 10.0, 0.0, nodes, ShapeMethod::Efg, 2.5, {1e4, 1e4, 100.0});
  b.rhoA = 1.0;
  b.rhoI = 0.5;
  s.beams.push_back(b);
  s.supports.push_back({0, 0.0, {true, true, false}, "support.0", ""});
  s.supports.push_back({0, 10.0, {false, true, false}, "support.1", ""});
  return s;
}

// Largest generalized eigenvalue of (J' K J, M(q)), all dense: K the tangent of the strain
// energy at d(q), J = dd/dq column by column (d is linear in qdot: J e_i = fullVelocity(q, e_i)).
double denseMaxEigenvalue(const Dynamics& dyn, const Eigen::VectorXd& q) {
  const Model& m = dyn.model();
  Eigen::VectorXd d(m.fullSize);
  dyn.expand(q, d);
  std::vector<Eigen::Triplet<double>> trip;
  strainEnergy(m, d, false, nullptr, &trip);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(m.fullSize, m.fullSize);
  for (const auto& t : trip) K(t.row(), t.col()) += t.value();
  Eigen::MatrixXd J(m.fullSize, m.freeSize);
  for (int i = 0; i < m.freeSize; ++i)
    J.col(i) = dyn.fullVelocity(q, Eigen::VectorXd::Unit(m.freeSize, i));
  const Eigen::MatrixXd Kq = J.transpose() * K * J;
  const Eigen::MatrixXd Kh = 0.5 * (Kq + Kq.transpose());
  return test::generalizedEigenvalues(Kh, dyn.generalizedMass(q)).maxCoeff();
}

}  // namespace

// The bound of the base step: |R(iy)|^2 = 1 - y^6/72 + y^8/576 is 1 at y = 2 sqrt 2, below 1
// inside and above outside. (The negative real axis ends at 2.785, but an undamped beam's
// eigenvalues are imaginary: that is the limit the runs below measure.)
TEST(StepLimit, Rk4BoundIsTheImaginaryAxisLimit) {
  EXPECT_NEAR(rk4Gain(kRk4Bound), 1.0, 1e-14);
  EXPECT_LT(rk4Gain(0.999 * kRk4Bound), 1.0);
  EXPECT_GT(rk4Gain(1.001 * kRk4Bound), 1.0);
}

// The power iteration finds the largest eigenvalue of M(q)^-1 J' K J, here against a dense
// generalized eigensolver: a free beam at rest, and the translational joint (exact M(q),
// the slider's coordinate xi) at a deformed state with the slider far along the rail.
TEST(StepLimit, EstimateIsTheLargestEigenvalueOfTheTangent) {
  {
    const Model m = Model::build(simplySupported(11));
    const Dynamics dyn = Dynamics::build(m);
    const Eigen::VectorXd q = Eigen::VectorXd::Zero(m.freeSize);
    const double ref = denseMaxEigenvalue(dyn, q);
    EXPECT_NEAR(dyn.maxEigenvalue(q), ref, 1e-6 * ref);
  }
  const Scene scene = loadScene(test::scenepath("translational_joint.toml"));
  const Model m = buildModel(scene);
  const Dynamics dyn = Dynamics::build(m);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(m.freeSize);
  for (int i = 0; i < m.freeSize; ++i) q[i] = 0.02 * std::sin(1.3 * i);
  q[m.joints[0].xi] = 6.5;
  const double ref = denseMaxEigenvalue(dyn, q);
  EXPECT_NEAR(dyn.maxEigenvalue(q), ref, 1e-6 * ref);
}

// Just below the estimated limit the run is stable, just above it the simulator stops with
// the clear error (not NaN): a simply supported beam given a kick at one node (every mode,
// the highest included, is excited), 1 % either side of 2 sqrt 2 / omega_max. Below, RK4
// multiplies each mode's energy by |R|^2 < 1 every step, so the energy cannot grow; above,
// the highest mode grows by |R(2.857 i)| = 1.07 per step: the energy check catches it at step
// 287, when it has created more energy than the kick gave (the displacements pass their bound
// at step 572). The ±1 % pins the estimate and the
// bound (the real axis's 2.785 is 1.5 % lower: "just above" it would run stably).
TEST(StepLimit, JustBelowTheLimitIsStableJustAboveIsDetected) {
  const Model m = Model::build(simplySupported(21));
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
  const Dynamics& dyn = *dynamics;
  State s0 = dyn.initialState();
  s0.qdot[m.freeIndex[3 * 7 + 1]] = 1e-3;  // v of node 7
  const StepLimit limit = stepLimit(dyn, s0.q, m.solver);
  ASSERT_TRUE(std::isfinite(limit.limit()));
  const double E0 = dyn.kineticEnergy(s0.q, s0.qdot);
  for (double f : {0.99, 1.01}) {
    SolverSpec spec = m.solver;
    spec.dt = f * limit.limit();
    spec.tEnd = 3000 * spec.dt;
    Simulator sim(dynamics, spec);
    State s = s0;
    bool ok = true;
    while (ok && !sim.finished(s)) ok = sim.advance(s);
    if (f < 1.0) {
      EXPECT_TRUE(ok) << sim.failure().message;
      EXPECT_LE(dyn.kineticEnergy(s.q, s.qdot) + dyn.potentialEnergy(s.q), E0 * (1.0 + 1e-9));
      continue;
    }
    ASSERT_FALSE(ok) << "dt = 1.01 x the limit ran 3000 steps";
    const StepFailure& fail = sim.failure();
    EXPECT_TRUE(s.q.allFinite() && s.qdot.allFinite());  // the last good state
    EXPECT_NE(fail.message.find("energy was created"), std::string::npos) << fail.message;
    EXPECT_NE(fail.message.find("stability limit"), std::string::npos) << fail.message;
    EXPECT_LT(fail.step, 400) << "before the displacements blow up (step 572)";
    EXPECT_DOUBLE_EQ(fail.suggestedDt, kAutoStepSafety * limit.limit());
    // the suggestion runs as long without failing
    spec.dt = fail.suggestedDt;
    spec.tEnd = 3000 * spec.dt;
    Simulator again(dynamics, spec);
    State s2 = s0;
    while (!again.finished(s2)) ASSERT_TRUE(again.advance(s2)) << again.failure().message;
  }
}

// An engaged end stop is integrated in sub-steps sized from its own frequency, never by the
// base step, so its spring stays out of the base step's limit: a slider that starts inside
// the stop's gap (at the rail's end) has the same limit as with the stop disabled, while the
// spring alone would lower it a hundredfold.
TEST(StepLimit, EngagedStopsStayOutOfTheBaseStepLimit) {
  const std::vector<std::string> atEnd{"beam.N.start=[-16.0, 0.0]", "beam.N.end=[4.0, 0.0]"};
  auto build = [&](bool stop) {
    std::vector<std::string> sets = atEnd;
    sets.push_back(std::string("joint.B.end_stop.enabled=") + (stop ? "true" : "false"));
    return std::make_unique<Model>(
        buildModel(loadScene(test::scenepath("translational_joint.toml"), sets)));
  };
  const auto withStop = build(true), without = build(false);
  const Dynamics dyn = Dynamics::build(*withStop), dyn0 = Dynamics::build(*without);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(withStop->freeSize);
  ASSERT_EQ(dyn.stopSide(0, q), +1) << "the slider starts inside the stop's gap";
  const StepLimit a = stepLimit(dyn, q, withStop->solver), b = stepLimit(dyn0, q, without->solver);
  EXPECT_DOUBLE_EQ(a.omegaMax, b.omegaMax);
  EXPECT_GT(std::sqrt(dyn.maxEigenvalue(q, 300, true)), 100.0 * a.omegaMax);
}

// solver.dt = "auto" takes kAutoStepSafety of the limit at t = 0 and runs the paper's flying
// spaghetti to the end (15 s, 3086 steps of 4.86e-3 instead of 15000 of 1e-3); after the
// pulse the energy is conserved to RK4's dissipation (measured 3.4e-5 relative; 1e-6 at dt = 1e-3).
TEST(StepLimit, AutoStepRunsTheFlyingSpaghetti) {
  const Scene scene = loadScene(test::scenepath("flying_spaghetti.toml"), {"solver.dt=auto"});
  const Model m = buildModel(scene);
  ASSERT_TRUE(m.solver.autoDt);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
  const Dynamics& dyn = *dynamics;
  Simulator sim(dynamics, m.solver);
  const StepLimit l = stepLimit(dyn, dyn.initialState().q, m.solver);
  EXPECT_DOUBLE_EQ(sim.dt(), kAutoStepSafety * l.limit());
  State s = dyn.initialState();
  double e0 = NAN, drift = 0.0;
  while (!sim.finished(s)) {
    ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    if (s.t < 2.5 + sim.dt()) continue;
    const double e = dyn.kineticEnergy(s.q, s.qdot) + dyn.potentialEnergy(s.q);
    if (std::isnan(e0)) e0 = e;
    drift = std::max(drift, std::abs(e - e0) / e0);
  }
  EXPECT_DOUBLE_EQ(s.t, 15.0);
  EXPECT_LT(drift, 1e-4);
}
