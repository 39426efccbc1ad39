// Gravity, point masses and support reactions against the closed forms of rigid bodies:
// scenes/pendulum.toml (stiff enough to be a rigid rod to about 1e-5), free fall, a compound
// pendulum with a tip mass, and the exact M(q) of a translational joint with a mass on its
// slider point.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <sstream>

#include "engine/loads.hpp"
#include "engine/observables.hpp"
#include "engine/reactions.hpp"
#include "engine/simulator.hpp"
#include "engine/static_solver.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;

// K(k), the complete elliptic integral of the first kind, by the arithmetic-geometric mean:
// K(k) = pi / (2 AGM(1, sqrt(1 - k^2))).
double ellipticK(double k) {
  double a = 1.0, b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 40 && std::abs(a - b) > 1e-16 * a; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return kPi / (2.0 * a);
}

// A rigid rod of mass m, length L, rotary inertia per length rhoI, with a tip mass M, pivoted
// at one end: I about the pivot, m_tot g d (the weight's moment arm when horizontal).
struct RigidPendulum {
  double I, mgd;
  double mass, d;  // total mass and the pivot's distance to the centre of mass
  // Released from rest at theta0 from the lowest position: T = 4 sqrt(I / mgd) K(sin(theta0/2)).
  double period(double theta0) const {
    return 4.0 * std::sqrt(I / mgd) * ellipticK(std::sin(0.5 * theta0));
  }
  // The pivot force on the rod at angle theta below the horizontal, released from rest at
  // theta = 0: R = m a_cm - m g with the centre of mass at d (cos theta, -sin theta),
  // theta_dot^2 = 2 mgd sin(theta) / I (energy), theta_ddot = mgd cos(theta) / I.
  Eigen::Vector2d pivotForce(double theta) const {
    const double w2 = 2.0 * mgd * std::sin(theta) / I, al = mgd * std::cos(theta) / I;
    const double ax = -d * (std::cos(theta) * w2 + std::sin(theta) * al);
    const double ay = d * (std::sin(theta) * w2 - std::cos(theta) * al);
    return {mass * ax, mass * ay + mass * kG};
  }
};

std::string sceneText(const std::string& name) {
  std::ifstream in(test::scenepath(name));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct BuiltScene {
  std::shared_ptr<const Dynamics> dyn;
  SolverSpec solver;
};

BuiltScene build(const std::string& text, const std::vector<std::string>& sets = {}) {
  const Scene scene = parseScene(text, "pendulum.toml", sets);
  BuiltScene r;
  r.dyn = std::make_shared<const Dynamics>(Dynamics::build(buildModel(scene)));
  r.solver = scene.spec.solver;
  return r;
}

// The pendulum's history: times at which the tip passes x = 0 (linear interpolation between
// steps), the pivot force around the first passage, the largest energy error.
struct PendulumTrace {
  std::vector<double> crossings;
  // Pivot force on the rod, mean over the window around the first passage, and the rigid
  // rod's at the same instants (at the rod's measured angle).
  Eigen::Vector2d reaction = Eigen::Vector2d::Zero(), rigid = Eigen::Vector2d::Zero();
  double maxEnergyError = 0.0;  // |E_kin + E_strain + E_gravity| / (m g d)
  double minGravity = 0.0;      // most negative E_gravity
  bool ok = true;
};

PendulumTrace trace(const BuiltScene& r, double tEnd, double window, const RigidPendulum& p) {
  PendulumTrace out;
  SolverSpec spec = r.solver;
  spec.tEnd = tEnd;
  Simulator sim(r.dyn, spec);
  const Dynamics& dyn = *r.dyn;
  const Beam& rod = dyn.model().beams[0];
  State s = dyn.initialState();
  Eigen::VectorXd full(dyn.model().fullSize);
  double prevT = 0.0, prevX = rod.length;
  // The bottom is at T/4; the pivot force is averaged over [T/4 - window, T/4 + window] with
  // T/4 estimated from the rigid closed form first (the passage is measured below).
  struct Sample {
    double t;
    Eigen::Vector2d force, rigid;
  };
  std::vector<Sample> forces;
  while (!sim.finished(s)) {
    if (!sim.advance(s)) {
      out.ok = false;
      ADD_FAILURE() << sim.failure().message;
      return out;
    }
    dyn.expand(s.q, full);
    const Eigen::Vector2d tip =
        rod.reference(rod.length) + fieldAt(rod, full, rod.length).head<2>();
    const double x = tip.x();
    if ((prevX > 0.0) != (x > 0.0))
      out.crossings.push_back(prevT + (s.t - prevT) * prevX / (prevX - x));
    prevT = s.t;
    prevX = x;
    if (s.step % 25 == 0) {
      const Observables o = observe(dyn, s, true);
      out.maxEnergyError =
          std::max(out.maxEnergyError, std::abs(o.kinetic + o.elastic() + o.gravity));
      out.minGravity = std::min(out.minGravity, o.gravity);
      if (!o.reactions.empty())
        forces.push_back(
            {s.t, o.reactions[0].value.head<2>(), p.pivotForce(std::atan2(-tip.y(), tip.x()))});
    }
  }
  if (out.crossings.empty()) return out;
  int n = 0;
  for (const Sample& f : forces)
    if (std::abs(f.t - out.crossings[0]) <= window) {
      out.reaction += f.force;
      out.rigid += f.rigid;
      ++n;
    }
  out.reaction /= n;
  out.rigid /= n;
  return out;
}

// The scene's rod: m = rhoA L = 1, L = 1, rhoI = 1e-2.
RigidPendulum sceneRod() {
  const double m = 1.0, L = 1.0, rhoI = 1e-2;
  return {m * L * L / 3.0 + rhoI * L, m * kG * 0.5 * L, m, 0.5 * L};
}

const PendulumTrace& pendulumTrace() {
  static const PendulumTrace t = trace(build(sceneText("pendulum.toml")), 1.6, 0.02, sceneRod());
  return t;
}

}  // namespace

// Released from horizontal (amplitude 90 degrees): the tip passes the bottom at T/4 and again
// at 3T/4, T against the elliptic-integral closed form of the rigid rod. Measured: relative
// error 9.4e-6 (the rod's stretch under the pivot force is 2.5e-5 of its length).
TEST(Pendulum, LargeAmplitudePeriodMatchesEllipticIntegral) {
  const PendulumTrace& t = pendulumTrace();
  ASSERT_TRUE(t.ok);
  ASSERT_GE(t.crossings.size(), 2u);
  const double T = 2.0 * (t.crossings[1] - t.crossings[0]);
  const double Tref = sceneRod().period(kPi / 2);
  std::printf("pendulum period %.9f, rigid closed form %.9f, relative error %.2e\n", T, Tref,
              std::abs(T / Tref - 1.0));
  EXPECT_NEAR(T / Tref, 1.0, 2e-5);
  EXPECT_NEAR(t.crossings[0] / (0.25 * Tref), 1.0, 2e-5);
}

// At the lowest point the pivot pushes up with m g (1 + 2 m d^2 / I) (centripetal m d omega^2,
// omega^2 = 2 m g d / I from energy; no tangential force there) = 5/2 m g for I = m L^2 / 3.
// The release excites bending and axial vibrations (about 1.5e3 rad/time) of the force, so it
// is averaged over +-0.02 time (about 10 of their periods) around the passage, and so is the
// rigid rod's force at the rod's measured angle (it falls by 0.3 % over the window).
// Measured: 24.01493 against 24.01510 (7e-6); x: -0.016 against -0.004.
TEST(Pendulum, PivotForceAtLowestPointIsFiveHalvesWeight) {
  const PendulumTrace& t = pendulumTrace();
  ASSERT_TRUE(t.ok);
  const RigidPendulum p = sceneRod();
  const double m = 1.0, d = 0.5;
  const double bottom = m * kG * (1.0 + 2.0 * m * d * d / p.I);
  EXPECT_NEAR(p.pivotForce(kPi / 2).y(), bottom, 1e-12);  // the two closed forms agree
  std::printf(
      "pivot force around the bottom (%.6f, %.6f), rigid rod (%.6f, %.6f); at the "
      "bottom %.6f (5/2 m g = %.4f)\n",
      t.reaction.x(), t.reaction.y(), t.rigid.x(), t.rigid.y(), bottom, 2.5 * m * kG);
  EXPECT_NEAR(t.reaction.y() / t.rigid.y(), 1.0, 1e-3);
  EXPECT_LT(std::abs(t.reaction.x() - t.rigid.x()), 1e-3 * bottom);
  // rhoI's share: I is 3 % above m L^2 / 3, the force 2 % below 5/2 m g.
  EXPECT_NEAR(bottom / (2.5 * m * kG), 1.0, 0.03);
}

// Gravity is a potential: E_kin + E_strain + E_gravity stays at its start value 0 (measured:
// within 5.1e-9 of m g d), while E_gravity itself falls to -m g d at the bottom.
TEST(Pendulum, EnergyWithGravityIsConserved) {
  const PendulumTrace& t = pendulumTrace();
  ASSERT_TRUE(t.ok);
  const double mgd = sceneRod().mgd;
  std::printf("largest |E_kin + E_strain + E_gravity| %.3e of m g d\n", t.maxEnergyError / mgd);
  EXPECT_LT(t.maxEnergyError, 1e-6 * mgd);
  EXPECT_NEAR(t.minGravity / -mgd, 1.0, 1e-3);
}

// A point mass M at the tip: the compound pendulum I = m L^2/3 + rhoI L + M L^2 and
// m_tot g d = (m L/2 + M L) g, released from horizontal. Measured: period 4.2e-5 above the
// closed form (the bob's pull stretches the rod by about 1e-4).
TEST(PointMass, TipMassGivesCompoundPendulumPeriod) {
  const std::string text = sceneText("pendulum.toml") +
                           "\n[[mass]]\nname = \"bob\"\nbeam = \"rod\"\nat = \"end\"\nm = 2.0\n";
  const BuiltScene r = build(text);
  const double M = 2.0;
  const RigidPendulum p{1.0 / 3.0 + 1e-2 + M, (0.5 + M) * kG, 1.0 + M, (0.5 + M) / (1.0 + M)};
  const PendulumTrace t = trace(r, 2.0, 0.02, p);
  ASSERT_TRUE(t.ok);
  ASSERT_GE(t.crossings.size(), 2u);
  const double T = 2.0 * (t.crossings[1] - t.crossings[0]);
  std::printf("compound pendulum period %.9f, closed form %.9f, relative error %.2e\n", T,
              p.period(kPi / 2), std::abs(T / p.period(kPi / 2) - 1.0));
  EXPECT_NEAR(T / p.period(kPi / 2), 1.0, 5e-5);
  // The pivot force around the bottom, against the compound pendulum's.
  EXPECT_NEAR(t.reaction.y() / t.rigid.y(), 1.0, 1e-3);
}

// Without supports every point falls at g: d = 1/2 g t^2 to round-off (RK4 integrates a
// constant acceleration exactly, and the consistent load is M_full times the rigid
// acceleration field), with or without a point mass; the centre of mass of beam and mass
// falls at g.
TEST(Gravity, FreeBeamFallsAsRigidBody) {
  std::string text = sceneText("pendulum.toml");
  text.replace(text.find("[[support]]"), text.find("[view]") - text.find("[[support]]"), "");
  for (bool withMass : {false, true}) {
    const BuiltScene r = build(text + (withMass ? "\n[[mass]]\nname = \"block\"\nbeam = \"rod\"\n"
                                                  "at = 0.3\nm = 0.5\nJ = 0.01\n"
                                                : ""),
                               {"gravity=[1.5, -9.81]"});
    SolverSpec spec = r.solver;
    spec.tEnd = 0.2;
    Simulator sim(r.dyn, spec);
    State s = r.dyn->initialState();
    while (!sim.finished(s)) ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    const Model& m = r.dyn->model();
    Eigen::VectorXd full(m.fullSize);
    r.dyn->expand(s.q, full);
    const Eigen::Vector2d g(1.5, -9.81), ref = 0.5 * g * s.t * s.t;
    double err = 0.0;
    for (int i = 0; i < m.beams[0].nodes(); ++i)
      err = std::max(err, (full.segment<2>(3 * i) - ref).norm() + std::abs(full[3 * i + 2]));
    EXPECT_LT(err, 1e-12) << "with mass " << withMass;
    // The centre of mass of the beam (observables) and the point mass (its node's values).
    const Observables o = observe(*r.dyn, s);
    Eigen::Vector2d cm = 1.0 * o.beams[0].centreOfMass;
    double total = 1.0;
    if (withMass) {
      const PointMass& p = m.masses[0];
      cm += p.m * (m.beams[0].reference(p.at) + full.segment<2>(p.full));
      total += p.m;
      // The momentum includes the mass: m_tot g t.
      EXPECT_LT((o.momentum - total * g * s.t).norm(), 1e-11);
    }
    cm /= total;
    const Eigen::Vector2d cm0(withMass ? (0.5 + 0.5 * 0.3) / 1.5 : 0.5, 0.0);
    EXPECT_LT((cm - cm0 - ref).norm(), 1e-12);
  }
}

// A mass on a translational joint's slider point enters M_full (m on its u, v diagonal, J on
// psi) and through it the joint's exact M(q) = J' M_full J (against J by finite differences at
// a state far along the rail).
TEST(PointMass, EntersExactJointMassMatrix) {
  const std::string base = sceneText("translational_joint.toml");
  const BuiltScene plain = build(base);
  const BuiltScene loaded = build(base +
                                  "\n[[mass]]\nname = \"slider\"\nbeam = \"M\"\nat = \"end\"\n"
                                  "m = 3.0\nJ = 0.25\n");
  const Model& m = loaded.dyn->model();
  const int u = m.joints[0].uFull;
  const Eigen::MatrixXd diff =
      Eigen::MatrixXd(loaded.dyn->fullMass()) - Eigen::MatrixXd(plain.dyn->fullMass());
  EXPECT_NEAR(diff(u, u), 3.0, 1e-14);
  EXPECT_NEAR(diff(u + 1, u + 1), 3.0, 1e-14);
  EXPECT_NEAR(diff(u + 2, u + 2), 0.25, 1e-14);
  EXPECT_NEAR(diff.cwiseAbs().sum(), 6.25, 1e-13);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(m.freeSize);
  for (int i = 0; i < m.freeSize; ++i) q[i] = 0.1 * std::sin(1.3 * i + 0.4);
  q[m.joints[0].xi] = 7.3;
  const double h = 1e-6;
  Eigen::MatrixXd J(m.fullSize, m.freeSize);
  Eigen::VectorXd a(m.fullSize), b(m.fullSize);
  for (int i = 0; i < m.freeSize; ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    loaded.dyn->expand(qp, a);
    loaded.dyn->expand(qm, b);
    J.col(i) = (a - b) / (2 * h);
  }
  const Eigen::MatrixXd ref = J.transpose() * Eigen::MatrixXd(loaded.dyn->fullMass()) * J;
  const Eigen::MatrixXd M = loaded.dyn->generalizedMass(q);
  EXPECT_LT((M - ref).cwiseAbs().maxCoeff(), 1e-8 * ref.cwiseAbs().maxCoeff());
  // The sliding coordinate carries the mass: its diagonal grows by about m.
  const int xi = m.joints[0].xi;
  EXPECT_NEAR(M(xi, xi) - plain.dyn->generalizedMass(q)(xi, xi), 3.0, 0.1);
}

// A scene without gravity builds no gravity vector and has no E_gravity.
TEST(Gravity, AbsentMeansNoGravityCode) {
  const BuiltScene r = build(sceneText("translational_joint.toml"));
  EXPECT_FALSE(r.dyn->hasGravity());
  EXPECT_EQ(r.dyn->gravityForce().size(), 0);
  const Observables o = observe(*r.dyn, r.dyn->initialState());
  EXPECT_FALSE(o.hasGravity);
  EXPECT_EQ(o.gravity, 0.0);
}

// The consistent gravity load sums to the weight of beam and masses, (rhoA L + m) g.
TEST(Gravity, ConsistentLoadSumsToWeight) {
  const BuiltScene r = build(sceneText("pendulum.toml") +
                             "\n[[mass]]\nname = \"block\"\nbeam = \"rod\"\nat = 0.45\nm = 0.7\n");
  const Model& m = r.dyn->model();
  const Eigen::VectorXd f = gravityLoad(m);
  double fx = 0.0, fy = 0.0;
  for (int i = 0; i < m.fullSize; i += 3) {
    fx += f[i];
    fy += f[i + 1];
  }
  EXPECT_NEAR(fx, 0.0, 1e-14);
  EXPECT_NEAR(fy, -(1.0 + 0.7) * kG, 1e-12);
}

// The scene keys with --set: gravity and a mass's values.
TEST(Gravity, SceneKeysTakeOverrides) {
  const std::string text = sceneText("pendulum.toml") +
                           "\n[[mass]]\nname = \"block\"\nbeam = \"rod\"\nat = \"end\"\nm = 2.0\n";
  const Scene s = parseScene(text, "p.toml", {"gravity=[0.5, -1.0]", "mass.block.m=3.5"});
  EXPECT_TRUE(s.spec.hasGravity);
  EXPECT_EQ(s.spec.gravity, Eigen::Vector2d(0.5, -1.0));
  ASSERT_EQ(s.spec.masses.size(), 1u);
  EXPECT_EQ(s.spec.masses[0].m, 3.5);
  EXPECT_EQ(s.spec.masses[0].at, 1.0);
  EXPECT_EQ(s.spec.supports[0].name, "pivot");
}

// The reactions are the forces the supports exert: Newton's second law for the whole
// translational-joint mechanism (no gravity, the load a pure torque), dP/dt = R_A + R_D, with
// dP/dt by central differences of the momentum before the first contact. The roller D is moved
// to the rail's start C, so that the slider (s from 4 towards 0) stays within the rail's support
// radius of it: D's reaction includes what the joint passes on to it (without that share the
// balance is off by 30 %; measured with it: 4.2e-6 of the largest reaction). The
// step is 1/40 of the scene's: the reactions carry the beams' vibrations (omega dt = 0.4 at
// the scene's step), which a central difference over two steps of 1e-3 misses by 3 %.
TEST(Reactions, SupportForcesBalanceTheMomentumRate) {
  const BuiltScene r =
      build(sceneText("translational_joint.toml"), {"solver.dt=2.5e-5", "support.D.at=start"});
  SolverSpec spec = r.solver;
  spec.tEnd = 0.6;
  Simulator sim(r.dyn, spec);
  State s = r.dyn->initialState();
  std::vector<State> states;
  while (!sim.finished(s)) {
    ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    if (s.t > 0.5 - 1e-9) states.push_back(s);
  }
  double worst = 0.0, scale = 0.0;
  for (std::size_t k = 1; k + 1 < states.size(); k += 400) {
    const Observables a = observe(*r.dyn, states[k - 1]), c = observe(*r.dyn, states[k + 1]);
    const Observables o = observe(*r.dyn, states[k], true);
    const Eigen::Vector2d rate = (c.momentum - a.momentum) / (states[k + 1].t - states[k - 1].t);
    ASSERT_EQ(o.reactions.size(), 2u);
    const Eigen::Vector2d sum = o.reactions[0].value.head<2>() + o.reactions[1].value.head<2>();
    EXPECT_EQ(o.reactions[0].value[2], 0.0);  // A is a pin: no moment
    EXPECT_EQ(o.reactions[1].value[0], 0.0);  // D is a roller: v only
    worst = std::max(worst, (sum - rate).norm());
    scale = std::max(scale, sum.norm());
  }
  std::printf("|R_A + R_D - dP/dt| <= %.3e of max |R| = %.4g\n", worst / scale, scale);
  EXPECT_LT(worst, 1e-4 * scale);
}

// With plain MLS and a penalty pivot nothing is fixed; the reaction is the penalty row's
// force -alpha g (its multiplier), and around the bottom it is the rigid rod's again (alpha =
// 1e6: the pivot gives by 2.5e-5 at the bottom, and the step of the scene stays stable).
TEST(Reactions, PenaltyPivotGivesTheRigidRodsForce) {
  const BuiltScene r =
      build(sceneText("pendulum.toml"),
            {"beam.rod.discretization.boundary=penalty", "beam.rod.discretization.penalty=1e6"});
  const PendulumTrace t = trace(r, 0.6, 0.02, sceneRod());
  ASSERT_TRUE(t.ok);
  ASSERT_GE(t.crossings.size(), 1u);
  std::printf("penalty pivot around the bottom (%.6f, %.6f), rigid rod (%.6f, %.6f)\n",
              t.reaction.x(), t.reaction.y(), t.rigid.x(), t.rigid.y());
  EXPECT_NEAR(t.reaction.y() / t.rigid.y(), 1.0, 1e-3);
}

// In statics the weight is a dead load: the cantilever of scenes/cantilever.toml under its own
// weight (rhoA = 1, g = 1 down) is the same as under its uniform load p = 1 (the consistent load
// integral rhoA g N_i is integral p N_i), to round-off. (Both tips are at -613.346, the
// 11-node EFG discretization's 1.9 % from the Timoshenko beam's -(p L^4/(8 EI) + p L^2/(2 GA)).)
TEST(Gravity, StaticSelfWeightIsTheUniformLoad) {
  const std::string text = sceneText("cantilever.toml");
  const Model loaded = buildModel(parseScene(text, "c.toml", {}));
  const Model weighed = buildModel(parseScene(
      text, "c.toml", {"load.0.q=[0.0, 0.0]", "beam.cantilever.rhoA=1", "gravity=[0.0, -1.0]"}));
  const StaticResult a = solveStatic(loaded), b = solveStatic(weighed);
  ASSERT_TRUE(a.converged && b.converged);
  EXPECT_LT((a.d - b.d).cwiseAbs().maxCoeff(), 1e-12 * a.d.cwiseAbs().maxCoeff());
  const Beam& beam = weighed.beams[0];
  EXPECT_LT(fieldAt(beam, b.d, beam.length)[1], -600.0);
}

// A point mass at an interior FEM node adds m, m, J on that node's diagonal.
TEST(PointMass, SitsOnAnInteriorFemNode) {
  std::string text = sceneText("pendulum.toml");
  text.replace(text.find("method = \"efg\""), 14, "method = \"fem\"");
  const BuiltScene plain = build(text);
  const BuiltScene loaded =
      build(text + "\n[[mass]]\nname = \"block\"\nbeam = \"rod\"\nat = 0.4\nm = 0.2\nJ = 0.03\n");
  const Model& m = loaded.dyn->model();
  ASSERT_EQ(m.masses.size(), 1u);
  EXPECT_EQ(m.masses[0].node, 4);  // x = 0.4 of 11 regular nodes on [0, 1]
  const Eigen::MatrixXd diff =
      Eigen::MatrixXd(loaded.dyn->fullMass()) - Eigen::MatrixXd(plain.dyn->fullMass());
  const int u = m.masses[0].full;
  // (To round-off: the mass is summed with the beam's own entries.)
  EXPECT_NEAR(diff(u, u), 0.2, 1e-15);
  EXPECT_NEAR(diff(u + 1, u + 1), 0.2, 1e-15);
  EXPECT_NEAR(diff(u + 2, u + 2), 0.03, 1e-15);
  EXPECT_NEAR(diff.cwiseAbs().sum(), 0.43, 1e-15);
}
