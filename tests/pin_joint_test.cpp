// Pins, welds and rollers (issue 13, engine/pin_joint.hpp): each checked against a reference
// built without them: the closed-form kinematics of the rigid linkage (Freudenstein's
// equation, the slider-crank's x_C(phi)), the same structure as one beam, a rotated copy of
// the scene, and the conservation laws of a free mechanism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "engine/static_solver.hpp"
#include "engine/strain_energy.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

// Runs scenes/<file> with overrides to tEnd; calls at(state, dynamics) after every step.
template <class F>
void runScene(const std::string& file, const std::vector<std::string>& sets, double tEnd, F at) {
  const Model model = buildModel(loadScene(test::scenepath(file), sets));
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(model));
  SolverSpec spec = model.solver;
  spec.tEnd = tEnd;
  Simulator sim(dynamics, spec);
  State s = dynamics->initialState();
  while (!sim.finished(s)) {
    ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    at(s, *dynamics);
  }
}

Eigen::Vector2d xy(const Eigen::Vector3d& p) {
  return p.head<2>();
}

// A pin or weld between x = atA of beam a and x = atB of beam b.
PinSpec joining(PinSpec::Kind kind, int a, double atA, int b, double atB, const std::string& name) {
  PinSpec p;
  p.kind = kind;
  p.name = name;
  p.beamA = a;
  p.atA = atA;
  p.beamB = b;
  p.atB = atB;
  p.key = "joint." + name;
  return p;
}

}  // namespace

// The pinned points of the four-bar are one parameter each: their positions, evaluated on
// each beam from its own shape functions, agree to round-off at every step.
TEST(PinJoint, PinnedPointsCoincideToRoundOffThroughARun) {
  double worst = 0.0;
  runScene("four_bar.toml", {}, 0.5, [&](const State& s, const Dynamics& dyn) {
    if (s.step % 25 != 0) return;
    const Observables o = observe(dyn, s);
    worst = std::max(worst, (xy(o.beams[0].end) - xy(o.beams[1].start)).norm());  // B
    worst = std::max(worst, (xy(o.beams[1].end) - xy(o.beams[2].end)).norm());    // C
  });
  EXPECT_LT(worst, 1e-14 * 4.0);
}

// Stiff links (rigidities x 1e4) move as the rigid crank-rocker: the crank angle theta2 and
// the rocker angle theta4, read off the joint positions, satisfy Freudenstein's equation
//   K1 cos(theta4) - K2 cos(theta2) + K3 = cos(theta2 - theta4),
// K1 = d/a, K2 = d/c, K3 = (a^2 - b^2 + c^2 + d^2) / (2 a c), for a = 1, b = sqrt(17), c = 2,
// d = 4 (scenes/four_bar.toml). The residual falls with the compliance (x 1e2 -> x 1e4).
TEST(PinJoint, StiffFourBarSatisfiesFreudensteinsEquation) {
  const double a = 1.0, b = std::sqrt(17.0), c = 2.0, d = 4.0;
  const double K1 = d / a, K2 = d / c, K3 = (a * a - b * b + c * c + d * d) / (2.0 * a * c);
  std::vector<double> worst;
  double turned = 0.0;
  for (const char* factor : {"1e2", "1e4"}) {
    // Fewer nodes than the scene's: the stiff links need small steps (RK4 limit ~ 1/omega_max).
    std::vector<std::string> sets{"load.torque.moment=200", "beam.crank.discretization.nodes=3",
                                  "beam.coupler.discretization.nodes=5",
                                  "beam.rocker.discretization.nodes=4"};
    for (const char* beam : {"crank", "coupler", "rocker"}) {
      for (const char* k : {"EA", "GA", "EI"}) {
        const double base = std::string(k) == "EI" ? 20.0 : 1e5;
        sets.push_back(std::string("beam.") + beam + "." + k + "=" +
                       std::to_string(base * std::stod(factor)));
      }
    }
    double w = 0.0;
    runScene("four_bar.toml", sets, 0.3, [&](const State& s, const Dynamics& dyn) {
      if (s.step % 20 != 0) return;
      const Observables o = observe(dyn, s);
      const Eigen::Vector2d B = xy(o.beams[0].end), C = xy(o.beams[2].end);
      const double theta2 = std::atan2(B.y(), B.x());
      const double theta4 = std::atan2(C.y(), C.x() - d);
      w = std::max(w, std::abs(K1 * std::cos(theta4) - K2 * std::cos(theta2) + K3 -
                               std::cos(theta2 - theta4)));
      turned = std::max(turned, std::abs(theta2 - std::acos(-1.0) / 2.0));
    });
    worst.push_back(w);
  }
  std::printf("[ measured ] Freudenstein residual x1e2 %.3g, x1e4 %.3g\n", worst[0], worst[1]);
  EXPECT_GT(turned, 1.0) << "the crank must turn through a good part of its range";
  EXPECT_LT(worst[1], 1e-4);  // measured 2.4e-5 (x 1e2: 9.2e-3)
  EXPECT_LT(worst[1], worst[0] / 100.0) << "x1e2: " << worst[0] << ", x1e4: " << worst[1];
}

// The slider-crank with stiff links, driven by its motor: C stays on the ground line (v fixed
// by the roller) and follows the rigid kinematics x_C = r cos(phi) + sqrt(l^2 - r^2 sin^2(phi))
// of the crank angle phi read off B, and phi itself is the drive's phi0 + g(t) (engine/
// drive_profile.hpp: a ramp of 0.1 s to 6 rad/s, g = 6 (t - 0.05) after it).
TEST(PinJoint, StiffSliderCrankFollowsTheRigidKinematics) {
  const double r = 1.0, l = std::sqrt(6.4), phi0 = std::atan2(0.8, 0.6);
  std::vector<std::string> sets{"drive.motor.rate=6", "drive.motor.ramp_time=0.1",
                                "solver.dt=2e-5"};
  for (const char* beam : {"crank", "rod"})
    for (const char* k : {"EA", "GA", "EI"})
      sets.push_back(std::string("beam.") + beam + "." + k + "=" +
                     std::to_string((std::string(k) == "EI" ? 200.0 : 1e4) * 1e4));
  double worst = 0.0, offLine = 0.0, turned = 0.0, angle = 0.0;
  runScene("slider_crank.toml", sets, 0.4, [&](const State& s, const Dynamics& dyn) {
    if (s.step % 50 != 0) return;
    const Observables o = observe(dyn, s);
    const Eigen::Vector2d B = xy(o.beams[0].end), C = xy(o.beams[1].end);
    const double phi = std::atan2(B.y(), B.x());
    const double xc = r * std::cos(phi) + std::sqrt(l * l - r * r * std::sin(phi) * std::sin(phi));
    worst = std::max(worst, std::abs(C.x() - xc));
    offLine = std::max(offLine, std::abs(C.y()));
    const double prescribed =
        phi0 + (s.t < 0.1 ? 6.0 * (s.t * s.t / 0.2 +
                                   0.1 * (std::cos(20.0 * M_PI * s.t) - 1.0) / (4.0 * M_PI * M_PI))
                          : 6.0 * (s.t - 0.05));
    angle = std::max(angle, std::abs(std::remainder(phi - prescribed, 2.0 * M_PI)));
    turned = std::max(turned, std::abs(phi - phi0));
  });
  std::printf("[ measured ] |x_C - rigid x_C(phi)| %.3g, |y_C| %.3g, |phi_B - phi0 - g| %.3g\n",
              worst, offLine, angle);
  EXPECT_GT(turned, 1.0);
  EXPECT_LT(offLine, 1e-15);
  EXPECT_LT(worst, 1e-4 * l);
  EXPECT_LT(angle, 1e-4);
}

// A roller along a skew direction: the slider-crank turned by 30 degrees about A, its roller
// along (cos 30, sin 30), moves as the unturned one turned (the beam model is frame
// invariant, so only round-off separates them).
TEST(PinJoint, SkewRollerMovesAsTheTurnedScene) {
  const double a = std::acos(-1.0) / 6.0;
  auto turn = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2d(std::cos(a) * p.x() - std::sin(a) * p.y(),
                           std::sin(a) * p.x() + std::cos(a) * p.y());
  };
  std::vector<Eigen::Vector2d> plain, turned;
  runScene("slider_crank.toml", {}, 0.5, [&](const State& s, const Dynamics& dyn) {
    if (s.step % 100 == 0) plain.push_back(turn(xy(observe(dyn, s).beams[1].end)));
  });
  // Exact decimal text of the turned points, so that the two scenes differ only by the turn.
  auto exact = [](double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  auto at = [&](double x, double y) {
    const Eigen::Vector2d p = turn({x, y});
    return "[" + exact(p.x()) + "," + exact(p.y()) + "]";
  };
  const std::vector<std::string> sets{
      "beam.crank.end=" + at(0.6, 0.8), "beam.rod.start=" + at(0.6, 0.8),
      "beam.rod.end=" + at(3.0, 0.0),
      "support.C.slide=[" + exact(std::cos(a)) + "," + exact(std::sin(a)) + "]"};
  runScene("slider_crank.toml", sets, 0.5, [&](const State& s, const Dynamics& dyn) {
    if (s.step % 100 == 0) turned.push_back(xy(observe(dyn, s).beams[1].end));
  });
  ASSERT_EQ(plain.size(), turned.size());
  double worst = 0.0, moved = 0.0;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    worst = std::max(worst, (plain[i] - turned[i]).norm());
    moved = std::max(moved, (plain[i] - plain[0]).norm());
  }
  std::printf("[ measured ] skew roller against the turned scene %.3g\n", worst);
  EXPECT_GT(moved, 0.3);
  EXPECT_LT(worst, 1e-9);
}

namespace {

// Two FEM beams end to end along X, [0, L1] and [L1, L1 + L2], joined at x = L1, the first
// clamped at its start; a tip force P (and moment) at the far end.
ModelSpec twoBeams(PinSpec::Kind kind, int n1, int n2) {
  const Section sec{1e6, 5e5, 2e3};
  ModelSpec spec;
  spec.beams.push_back(test::straightBeam("left", 1.0, 0.0, n1, ShapeMethod::Fem, 2.0, sec));
  spec.beams.push_back(test::straightBeam("right", 1.5, 0.0, n2, ShapeMethod::Fem, 2.0, sec));
  spec.beams[1].start = {1.0, 0.0};
  spec.beams[1].end = {2.5, 0.0};
  SupportSpec clamp;
  clamp.fix = {true, true, true};
  clamp.key = "support.clamp";
  spec.supports.push_back(clamp);
  spec.pins.push_back(joining(kind, 0, 1.0, 1, 0.0, "J"));
  spec.solver.kind = SolverKind::Static;
  spec.solver.loadSteps = 4;
  return spec;
}

}  // namespace

// A weld makes two FEM beams one: welded [0, 1] (4 elements) + [1, 2.5] (6 elements) under a
// large tip load give the same nonlinear equilibrium as one beam [0, 2.5] with the same 10
// elements (the same element matrices assembled), to the solver's tolerance.
TEST(PinJoint, WeldedBeamsAreOneBeam) {
  ModelSpec two = twoBeams(PinSpec::Kind::Rigid, 5, 7);
  LoadSpec tip;
  tip.beam = 1;
  tip.at = 1.5;
  tip.force = {0.0, -400.0};
  tip.moment = 150.0;
  two.loads.push_back(tip);
  ModelSpec one = two;
  one.pins.clear();
  one.beams.pop_back();
  one.beams[0] =
      test::straightBeam("one", 2.5, 0.0, 11, ShapeMethod::Fem, 2.0, two.beams[0].section);
  one.loads[0].beam = 0;
  one.loads[0].at = 2.5;
  const Model m2 = Model::build(two), m1 = Model::build(one);
  EXPECT_EQ(m2.freeSize, m1.freeSize);
  const StaticResult r2 = solveStatic(m2), r1 = solveStatic(m1);
  ASSERT_TRUE(r2.converged && r1.converged) << r2.message << r1.message;
  // The right beam's end is the single beam's node 10 (u, v, psi at 30..32); its start the
  // left beam's end (node 4, 12..14).
  const Eigen::Vector3d tipTwo = r2.d.segment<3>(m2.beams[1].offset + 3 * 6);
  const Eigen::Vector3d tipOne = r1.d.segment<3>(3 * 10);
  EXPECT_GT(std::abs(tipOne.y()), 0.1) << "a large deflection";
  EXPECT_LT((tipTwo - tipOne).norm(), 1e-8 * tipOne.norm());
  EXPECT_EQ(r2.d.segment<3>(3 * 4), r2.d.segment<3>(m2.beams[1].offset));
}

// A pin transmits no moment: a moment on the far side of a hinge that a roller supports
// leaves the near, clamped side unloaded, and a force at the hinge loads it as a cantilever
// with a tip force alone (the same left beam without the right one).
TEST(PinJoint, PinTransmitsForceButNoMoment) {
  ModelSpec hinged = twoBeams(PinSpec::Kind::Revolute, 5, 7);
  SupportSpec roller;
  roller.beam = 1;
  roller.at = 1.5;
  roller.fix = {false, true, false};
  roller.key = "support.roller";
  hinged.supports.push_back(roller);
  LoadSpec atHinge;
  atHinge.beam = 1;
  atHinge.at = 0.0;
  atHinge.force = {0.0, -300.0};
  hinged.loads.push_back(atHinge);
  ModelSpec alone = hinged;
  alone.pins.clear();
  alone.beams.pop_back();
  alone.supports.pop_back();
  alone.loads[0].beam = 0;
  alone.loads[0].at = 1.0;
  const StaticResult rh = solveStatic(Model::build(hinged)), ra = solveStatic(Model::build(alone));
  ASSERT_TRUE(rh.converged && ra.converged) << rh.message << ra.message;
  EXPECT_GT(std::abs(ra.d[3 * 4 + 1]), 1e-3);
  EXPECT_LT((rh.d.head(15) - ra.d.head(15)).norm(), 1e-9 * ra.d.head(15).norm());
  // The far side turns about the hinge as a rigid bar (v linear from the hinge to the roller).
  const double vHinge = rh.d[3 * 4 + 1];
  const int right = 15;
  for (int k = 0; k < 7; ++k)
    EXPECT_NEAR(rh.d[right + 3 * k + 1], vHinge * (1.0 - k / 6.0), 1e-9 * std::abs(vHinge));
}

// A free mechanism (no supports): two beams pinned at a point, pushed and twisted by a pulse,
// then left alone. Linear momentum is constant to round-off after the pulse (the pin's forces
// are internal), angular momentum to RK4's truncation error.
TEST(PinJoint, FreeMechanismConservesMomenta) {
  const Section sec{1e4, 1e4, 50.0};
  ModelSpec spec;
  spec.beams.push_back(test::straightBeam("a", 1.0, 0.0, 5, ShapeMethod::Efg, 2.5, sec));
  spec.beams.push_back(test::straightBeam("b", 1.0, 1.0, 5, ShapeMethod::Efg, 2.5, sec));
  spec.beams[1].start = {0.5, 0.0};  // pinned at the middle of a, at b's start
  spec.beams[1].end = spec.beams[1].start + Eigen::Vector2d(std::cos(1.0), std::sin(1.0));
  for (BeamSpec& b : spec.beams) {
    b.rhoA = 1.0;
    b.rhoI = 0.01;
  }
  spec.pins.push_back(joining(PinSpec::Kind::Revolute, 0, 0.5, 1, 0.0, "P"));
  LoadSpec push;
  push.beam = 1;
  push.at = 1.0;
  push.force = {3.0, -1.0};
  push.moment = 2.0;
  push.history.kind = LoadHistory::Kind::Pulse;
  push.history.end = 0.2;
  spec.loads.push_back(push);
  spec.solver.kind = SolverKind::Dynamic;
  spec.solver.dt = 2e-4;
  spec.solver.tEnd = 1.0;
  const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(Model::build(spec)));
  Simulator sim(dyn, spec.solver);
  State s = dyn->initialState();
  Eigen::Vector2d P0 = Eigen::Vector2d::Zero();
  double H0 = 0.0, pDrift = 0.0, hDrift = 0.0;
  while (!sim.finished(s)) {
    ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    if (s.t < 0.2 || s.step % 50 != 0) continue;
    const Observables o = observe(*dyn, s);
    if (H0 == 0.0) {
      P0 = o.momentum;
      H0 = o.angularMomentum;
    }
    pDrift = std::max(pDrift, (o.momentum - P0).norm());
    hDrift = std::max(hDrift, std::abs(o.angularMomentum - H0) / std::abs(H0));
  }
  EXPECT_NEAR(P0.x(), 3.0 * 0.2, 1e-12);  // the impulse of the pulse
  EXPECT_NEAR(P0.y(), -1.0 * 0.2, 1e-12);
  EXPECT_LT(pDrift, 1e-12);
  EXPECT_LT(hDrift, 1e-7);
}

// Statics of the slider-crank with stiff links: the crank clamped at A, a force P along X on
// the slider C. The rigid mechanism's virtual work, M_A dphi + P dx_C = 0, gives the moment at A
// M_A = -P dx_C/dphi = P (r sin(phi) + r^2 sin(phi) cos(phi) / sqrt(l^2 - r^2 sin^2(phi))),
// = P at the drawn angle (sin = 0.8, cos = 0.6, sqrt(6.4 - 0.64) = 2.4). The clamp's moment is
// read off the equilibrium as f_int - f_ext at A's rotation (not from the reactions module).
TEST(PinJoint, StaticSliderCrankMatchesVirtualWork) {
  const double P = 100.0, r = 1.0, l = std::sqrt(6.4), s = 0.8, c = 0.6;
  std::vector<std::string> sets{"solver.kind=\"static\"", "support.A.fix=[\"u\",\"v\",\"phi\"]"};
  for (const char* beam : {"crank", "rod"})
    for (const char* k : {"EA", "GA", "EI"})
      sets.push_back(std::string("beam.") + beam + "." + k + "=" +
                     std::to_string((std::string(k) == "EI" ? 200.0 : 1e4) * 1e4));
  Scene scene = loadScene(test::scenepath("slider_crank.toml"), sets);
  scene.spec.drives.clear();  // clamped at A instead
  LoadSpec load;
  load.beam = 1;  // the rod's end, C
  load.at = l;
  load.force = {P, 0.0};
  load.key = "load.P";
  scene.spec.loads.push_back(load);
  const Model model = Model::build(scene.spec);
  const StaticResult res = solveStatic(model);
  ASSERT_TRUE(res.converged) << res.message;
  Eigen::VectorXd fint = Eigen::VectorXd::Zero(model.fullSize);
  efgsim::strainEnergy(model, res.d, false, &fint, nullptr);
  const double moment = fint[2];  // psi of the crank's node 0 (no external moment there)
  const double virtualWork = P * (r * s + r * r * s * c / std::sqrt(l * l - r * r * s * s));
  std::printf("[ measured ] clamp moment %.10g, virtual work %.10g\n", moment, virtualWork);
  EXPECT_NEAR(virtualWork, P, 1e-12 * P);
  EXPECT_NEAR(moment, virtualWork, 1e-4 * P) << "measured " << moment;
}

namespace {

// The slider-crank at step dt to t = 0.6: the largest |F - m a_cm| over both links, with F the
// sum of the forces on a link from the reactions module (A's pin and B's pin on the crank; B's
// pin, reversed, and the roller C on the rod) and a_cm the second difference of the link's
// centre of mass over three consecutive steps (an independent reference: Newton's second law
// for each link, which the reactions module never evaluates); also the largest pin force.
std::pair<double, double> newtonDefect(double dt) {
  const double mass[2] = {1.0, std::sqrt(6.4)};  // rhoA L of crank and rod
  std::vector<Observables> rows;
  std::vector<double> times;
  runScene("slider_crank.toml", {"solver.dt=" + std::to_string(dt)}, 0.6,
           [&](const State& s, const Dynamics& dyn) {
             rows.push_back(observe(dyn, s, true));
             times.push_back(s.t);
           });
  double worst = 0.0, largest = 0.0;
  for (std::size_t i = 1; i + 1 < rows.size(); ++i) {
    const Eigen::Vector2d B = rows[i].pins.at(0).force.head<2>();
    const Eigen::Vector2d F[2] = {rows[i].reactions.at(0).value.head<2>() + B,
                                  rows[i].reactions.at(1).value.head<2>() - B};
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d a =
          (rows[i + 1].beams[k].centreOfMass - 2.0 * rows[i].beams[k].centreOfMass +
           rows[i - 1].beams[k].centreOfMass) /
          (dt * dt);
      worst = std::max(worst, (F[k] - mass[k] * a).norm());
    }
    largest = std::max(largest, B.norm());
  }
  return {worst, largest};
}

}  // namespace

// The forces the pins and supports transmit obey Newton's law for each link: the defect is the
// second difference's truncation error, falling as dt^2 (dt 2e-4 -> 1e-4: a factor of about 4).
TEST(PinJoint, PinForcesAndReactionsMoveEachLinksCentreOfMass) {
  const auto [coarse, force] = newtonDefect(2e-4);
  const auto fine = newtonDefect(1e-4).first;
  std::printf("[ measured ] |F - m a_cm| dt 2e-4 %.3g, dt 1e-4 %.3g, largest pin force %.3g\n",
              coarse, fine, force);
  EXPECT_GT(force, 10.0);
  EXPECT_LT(fine, 2e-3 * force) << "coarse " << coarse << ", fine " << fine << ", force " << force;
  EXPECT_GT(coarse / fine, 3.0) << "coarse " << coarse << ", fine " << fine;
}

// A slider on a pinned rail: the joint scene with its rail's end D pinned to a post (a third
// beam, pinned to the ground at its foot) instead of rolling on the ground. The pin couples the
// rail's mass to the post's, so the joint's rank-one column (J7) must be solved on the block
// of M1 holding both: M(q) z = e_i for z = M(q)^-1 e_i, with M(q) = M0 + W S W' assembled
// densely (J6, no block solve), at a deformed state with the slider away from its start.
TEST(PinJoint, SliderOnAPinnedRailSolvesTheExactMassMatrix) {
  Scene scene = loadScene(test::scenepath("translational_joint.toml"));
  BeamSpec post = scene.spec.beams[0];
  post.name = "post";
  post.start = {20.0, -4.0};  // beam M's length and discretization
  post.end = {20.0, 0.0};
  scene.spec.beams.push_back(post);
  scene.spec.supports[1].beam = 2;  // D: now the post's foot, pinned to the ground
  scene.spec.supports[1].at = 0.0;
  scene.spec.supports[1].fix = {true, true, false};
  scene.spec.pins.push_back(joining(PinSpec::Kind::Revolute, 1, 20.0, 2, 4.0, "D2"));
  const Dynamics dyn = Dynamics::build(Model::build(scene.spec));
  Eigen::VectorXd q(dyn.size());
  for (int i = 0; i < q.size(); ++i) q[i] = 0.02 * std::sin(1.3 * i + 0.4);
  q[dyn.model().joints[0].xi] = 3.0;
  const Eigen::MatrixXd M = dyn.generalizedMass(q);
  DynamicsWorkspace ws = dyn.workspace();
  Eigen::VectorXd z(dyn.size());
  double worst = 0.0;
  for (int i = 0; i < dyn.size(); ++i) {
    dyn.inverseMassColumn(i, q, z, ws);
    worst = std::max(worst, (M * z - Eigen::VectorXd::Unit(dyn.size(), i)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-10);
}
