// [initial] (engine/initial_motion.hpp): a rigid motion of the whole scene at t = 0, checked
// against the closed forms of a rigid body's momenta and energy, and refused with its residual
// where a support or joint would have to move.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

// A free beam from (-1, 0) to (1, 0) (m = rhoA L = 2), EFG or FEM, translating at v0 and turning
// at omega about the origin, its centre of mass.
ModelSpec freeBeam(ShapeMethod method, Eigen::Vector2d v0, double omega) {
  ModelSpec spec;
  BeamSpec b = test::straightBeam("b", 2.0, 0.0, 9, method, 2.5, Section{1e4, 1e4, 100.0});
  b.start = {-1.0, 0.0};
  b.end = {1.0, 0.0};
  b.rhoA = 1.0;
  b.rhoI = 0.01;
  spec.beams.push_back(b);
  spec.solver.kind = SolverKind::Dynamic;
  spec.solver.dt = 1e-3;
  spec.solver.tEnd = 2.0;
  spec.initial.given = true;
  spec.initial.velocity = v0;
  spec.initial.angularVelocity = omega;
  return spec;
}

}  // namespace

// At t = 0: P = m v0, H = I omega with I = m L^2 / 12 + rhoI L about the centre, E_kin =
// m |v0|^2 / 2 + I omega^2 / 2, to round-off, with EFG (non-interpolating nodes: the linear
// field is reproduced, not interpolated) and FEM. Then no load acts: the centre of mass moves
// at v0 (a linear invariant, to round-off) and H stays (RK4's truncation error).
TEST(InitialMotion, RigidMotionHasTheRigidBodysMomentaAndEnergy) {
  const Eigen::Vector2d v0(0.5, 0.25);
  const double omega = 2.0, m = 2.0, I = m * 4.0 / 12.0 + 0.01 * 2.0;
  for (ShapeMethod method : {ShapeMethod::Efg, ShapeMethod::Fem}) {
    const ModelSpec spec = freeBeam(method, v0, omega);
    const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(Model::build(spec)));
    State s = dyn->initialState();
    const Observables o0 = observe(*dyn, s);
    EXPECT_LT((o0.momentum - m * v0).norm(), 1e-14);
    EXPECT_NEAR(o0.angularMomentum, I * omega, 1e-14);
    EXPECT_NEAR(o0.kinetic, 0.5 * m * v0.squaredNorm() + 0.5 * I * omega * omega, 1e-14);
    Simulator sim(dyn, spec.solver);
    double cmErr = 0.0, hErr = 0.0;
    while (!sim.finished(s)) {
      ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
      const Observables o = observe(*dyn, s);
      cmErr = std::max(cmErr, (o.beams[0].centreOfMass - v0 * s.t).norm());
      hErr = std::max(hErr, std::abs(o.angularMomentum - I * omega));
    }
    EXPECT_LT(cmErr, 1e-13);
    EXPECT_LT(hErr, 1e-6 * I * omega);
  }
}

// The pendulum turning about its pivot is consistent (the pivot is at rest): E_kin = I_pivot
// omega^2 / 2 with I_pivot = m L^2 / 3 + rhoI L. About another point the pivot would move: refused
// at the key, with the residual, and nothing is projected away.
TEST(InitialMotion, MotionThatMovesASupportIsRefusedWithItsResidual) {
  const double omega = 3.0, I = 1.0 / 3.0 + 1e-2;
  const Scene ok = loadScene(test::scenepath("pendulum.toml"));
  Scene turning = ok;
  turning.spec.initial.given = true;
  turning.spec.initial.angularVelocity = omega;
  const Dynamics dyn = Dynamics::build(Model::build(turning.spec));
  EXPECT_NEAR(observe(dyn, dyn.initialState()).kinetic, 0.5 * I * omega * omega, 1e-12);
  Scene elsewhere = turning;
  elsewhere.spec.initial.about = {0.5, 0.0};
  try {
    (void)Dynamics::build(Model::build(elsewhere.spec));
    FAIL() << "a motion that moves the pivot was accepted";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.key, "initial.angular_velocity");
    const std::string what = e.what();
    EXPECT_NE(what.find("a support fixes vdot = -1.5"), std::string::npos) << what;
    EXPECT_NE(what.find("residual 1.5"), std::string::npos) << what;
  }
}

// A closed loop turned about one ground pin moves the other: refused. The four-bar's links may
// translate together only if nothing is grounded: with its two ground pins, any rigid motion but
// rest is refused.
TEST(InitialMotion, FourBarAcceptsOnlyRest) {
  Scene scene = loadScene(test::scenepath("four_bar.toml"));
  scene.spec.initial.given = true;
  scene.spec.initial.angularVelocity = 1.0;  // about A
  EXPECT_THROW((void)Dynamics::build(Model::build(scene.spec)), ModelError);
  scene.spec.initial.angularVelocity = 0.0;
  scene.spec.initial.velocity = {1.0, 0.0};
  EXPECT_THROW((void)Dynamics::build(Model::build(scene.spec)), ModelError);
  scene.spec.initial.velocity = {0.0, 0.0};
  EXPECT_EQ(Dynamics::build(Model::build(scene.spec)).initialState().qdot.norm(), 0.0);
}

// The joint scene: D rolls on the ground (v fixed) and A is pinned, so a translation along X
// moves A: refused. Without supports the scene may turn and translate: the slider moves with its
// rail (xidot = 0) and its point has the field's velocity.
TEST(InitialMotion, JointsMoveWithTheRigidMotion) {
  Scene scene = loadScene(test::scenepath("translational_joint.toml"));
  scene.spec.initial.given = true;
  scene.spec.initial.velocity = {1.0, 0.0};
  EXPECT_THROW((void)Dynamics::build(Model::build(scene.spec)), ModelError);
  scene.spec.supports.clear();
  scene.spec.loads.clear();
  scene.spec.initial.angularVelocity = 0.5;
  const Dynamics dyn = Dynamics::build(Model::build(scene.spec));
  const State s = dyn.initialState();
  EXPECT_EQ(s.qdot[dyn.model().joints[0].xi], 0.0);
  // The slider point's velocity is the field's there (B = (4, 0)): (1 - 0.5 * 0, 0.5 * 4).
  const Eigen::VectorXd v = dyn.fullVelocity(s.q, s.qdot);
  const Joint& j = dyn.model().joints[0];
  EXPECT_NEAR(v[j.uFull], 1.0, 1e-12);
  EXPECT_NEAR(v[j.vFull], 2.0, 1e-12);
}
