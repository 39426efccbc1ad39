#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

struct Built {
  Scene scene;
  Model model;
  std::shared_ptr<const Dynamics> dyn;
};

std::unique_ptr<Built> build(const std::vector<std::string>& sets) {
  auto b = std::make_unique<Built>();
  b->scene = loadScene(test::scenepath("translational_joint.toml"), sets);
  b->model = buildModel(b->scene);
  b->dyn = std::make_shared<const Dynamics>(Dynamics::build(b->model));
  return b;
}

Eigen::VectorXd randomQ(const Model& m, double scale, double xi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd q(m.freeSize);
  for (int i = 0; i < m.freeSize; ++i) q[i] = u(rng);
  q[m.joints[0].xi] = xi;
  return q;
}

// J = dd/dq by central differences of d(q).
Eigen::MatrixXd jacobianFd(const Dynamics& dyn, const Eigen::VectorXd& q) {
  const Model& m = dyn.model();
  Eigen::MatrixXd J(m.fullSize, m.freeSize);
  Eigen::VectorXd a(m.fullSize), b(m.fullSize);
  const double h = 1e-6;
  for (int i = 0; i < m.freeSize; ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    dyn.expand(qp, a);
    dyn.expand(qm, b);
    J.col(i) = (a - b) / (2 * h);
  }
  return J;
}

// Runs the scene; `each` sees every step.
void run(const Built& b, double tEnd, const std::function<void(const State&)>& each,
         std::unique_ptr<Simulator>* simOut = nullptr) {
  SolverSpec spec = b.model.solver;
  spec.tEnd = tEnd;
  auto owned = std::make_unique<Simulator>(b.dyn, spec);
  Simulator& sim = *owned;
  State s = b.dyn->initialState();
  while (!sim.finished(s)) {
    ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    each(s);
  }
  if (simOut) *simOut = std::move(owned);
}

}  // namespace

// The exact mass matrix of the eliminated system (docs/joint-dynamics.md) is J^T M_full J,
// here against J formed by finite differences of d(q), at a deformed state far along the rail.
TEST(TranslationalJoint, ExactMassMatrixIsJtMJ) {
  const auto b = build({});
  const Eigen::VectorXd q = randomQ(b->model, 0.2, 7.3, 1);
  const Eigen::MatrixXd J = jacobianFd(*b->dyn, q);
  const Eigen::MatrixXd Mf(b->dyn->fullMass());
  const Eigen::MatrixXd ref = J.transpose() * Mf * J;
  const Eigen::MatrixXd M = b->dyn->generalizedMass(q);
  EXPECT_LT((M - ref).cwiseAbs().maxCoeff(), 1e-8 * ref.cwiseAbs().maxCoeff());
  // ... and it is not constant (the paper's Eq. 44 remark does not hold with the joint).
  const Eigen::MatrixXd M0 = b->dyn->generalizedMass(Eigen::VectorXd::Zero(b->model.freeSize));
  EXPECT_GT((M - M0).cwiseAbs().maxCoeff(), 1e-3 * ref.cwiseAbs().maxCoeff());
  // The velocity map is J too.
  const Eigen::VectorXd qd = randomQ(b->model, 1.0, 2.0, 2);
  EXPECT_LT((b->dyn->fullVelocity(q, qd) - J * qd).cwiseAbs().maxCoeff(), 1e-8);
}

// The implemented accelerations satisfy Lagrange's equations of T = 1/2 qd' M(q) qd and
// V = Pi_s + E_stop: M qdd + Mdot qd - dT/dq = -dV/dq + J' f_ext (all derivatives by central
// differences of the energies, independently of the implementation's terms).
TEST(TranslationalJoint, AccelerationsSatisfyLagrangesEquations) {
  const auto b = build({});
  const Dynamics& d = *b->dyn;
  const int n = b->model.freeSize;
  for (double xi : {3.1, -3.9995}) {  // free, and inside the start stop's gap
    const Eigen::VectorXd q = randomQ(b->model, 0.1, xi, 3);
    const Eigen::VectorXd qd = randomQ(b->model, 0.5, 1.7, 4);
    DynamicsWorkspace ws = d.workspace();
    Eigen::VectorXd qdd(n);
    d.acceleration(0.5, 0, q, qd, qdd, ws);
    const double h = 1e-6;
    Eigen::MatrixXd Mdot = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd dT(n), dV(n);
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd a = q, c = q;
      a[k] += h;
      c[k] -= h;
      Mdot += qd[k] * (d.generalizedMass(a) - d.generalizedMass(c)) / (2 * h);
      dT[k] = (d.kineticEnergy(a, qd) - d.kineticEnergy(c, qd)) / (2 * h);
      dV[k] = (d.potentialEnergy(a) + d.stopEnergy(a) - d.potentialEnergy(c) - d.stopEnergy(c)) /
              (2 * h);
    }
    Eigen::VectorXd fe(b->model.fullSize);
    d.externalForce(0.5, 0, fe);
    const Eigen::VectorXd Q = -dV + jacobianFd(d, q).transpose() * fe;
    const Eigen::VectorXd lhs = d.generalizedMass(q) * qdd + Mdot * qd - dT;
    EXPECT_LT((lhs - Q).cwiseAbs().maxCoeff(), 1e-7 * Q.cwiseAbs().maxCoeff()) << "xi = " << xi;
  }
}

// Constraint elimination: the slider point computed from beam M and the point at
// x_B^N + xi on beam N coincide to round-off at every step, through the contacts too.
TEST(TranslationalJoint, ConstraintHoldsToRoundoff) {
  const auto b = build({});
  double worst = 0.0;
  std::unique_ptr<Simulator> sim;
  run(
      *b, 1.6,
      [&](const State& s) {
        if (s.step % 5 == 0) worst = std::max(worst, b->dyn->jointResidual(0, s.q));
      },
      &sim);
  ASSERT_GE(sim->contacts().size(), 2u) << "the run must include contacts";
  EXPECT_LT(worst, 1e-13);
}

// E_kin + E_strain + E_stop - W_ext stays constant through the contacts: at the paper's
// dt = 1e-3 within 0.5 % of the work done (RK4's error on the fast motions the contacts
// excite), and it converges at fourth order as dt halves.
TEST(TranslationalJoint, EnergyBalanceHoldsThroughContacts) {
  std::vector<double> err;
  for (double dt : {1e-3, 5e-4}) {
    const auto b = build({"solver.dt=" + std::to_string(dt)});
    double worst = 0.0, work = 0.0;
    run(*b, 1.6, [&](const State& s) {
      if (s.step % 10 != 0) return;
      const Observables o = observe(*b->dyn, s);
      worst = std::max(worst, std::abs(o.total()));
      work = std::max(work, std::abs(o.work));
    });
    EXPECT_LT(worst, 5e-3 * work) << "dt = " << dt;
    err.push_back(worst / work);
  }
  EXPECT_LT(err[1], err[0] / 8.0);
}

// The paper's stiffness range: k = 1e8 .. 1e11 is stable at the base dt = 1e-3 (the engaged
// stop is sub-stepped), and the first contact starts at the same time.
TEST(TranslationalJoint, EndStopStiffnessRangeIsStableAtBaseStep) {
  std::vector<double> firstContact;
  for (double k : {1e8, 1e9, 1e10, 1e11}) {
    const auto b = build({"joint.B.end_stop.stiffness=" + std::to_string(k)});
    std::unique_ptr<Simulator> sim;
    double worst = 0.0, work = 0.0;
    run(
        *b, 1.4,
        [&](const State& s) {
          if (s.step % 10 != 0) return;
          const Observables o = observe(*b->dyn, s);
          worst = std::max(worst, std::abs(o.total()));
          work = std::max(work, std::abs(o.work));
        },
        &sim);
    ASSERT_FALSE(sim->contacts().empty()) << "k = " << k;
    firstContact.push_back(sim->contacts().front().tStart);
    EXPECT_LT(worst, 3e-2 * work) << "k = " << k;
    // the slider never passes the rail's end by more than the gap plus F/k
    for (const Contact& c : sim->contacts()) EXPECT_LT(c.peakForce / k, 1e-2) << "k = " << k;
  }
  for (double t : firstContact) EXPECT_NEAR(t, firstContact[1], 2e-3);
}

namespace {

// An independent rigid-body model of the same mechanism: crank M (length a, pinned at A,
// torque T) whose tip B slides on a rigid rail N (length l) whose end D slides on the ground.
// Coordinates (theta, s): crank angle and B's material coordinate on N. The rail's angle beta
// follows from D_y = 0: a sin(theta) + (l - s) sin(beta) = 0. Lagrange's equations with
// derivatives by central differences.
struct RigidSliderCrank {
  double a = 4.0, l = 20.0, rhoA = 1.0, rhoI = 0.1, torque = 100.0;
  // Rail centre and angle as functions of (theta, s).
  Eigen::Vector3d rail(const Eigen::Vector2d& q) const {
    const double th = q[0], s = q[1];
    const double sb = -a * std::sin(th) / (l - s), cb = std::sqrt(1.0 - sb * sb);
    const Eigen::Vector2d B(a * std::cos(th), a * std::sin(th));
    const Eigen::Vector2d G = B + (0.5 * l - s) * Eigen::Vector2d(cb, sb);
    return {G.x(), G.y(), std::atan2(sb, cb)};
  }
  Eigen::Matrix2d mass(const Eigen::Vector2d& q) const {
    const double h = 1e-6;
    Eigen::Matrix<double, 3, 2> J;
    for (int i = 0; i < 2; ++i) {
      Eigen::Vector2d p = q, m = q;
      p[i] += h;
      m[i] -= h;
      J.col(i) = (rail(p) - rail(m)) / (2 * h);
    }
    const double mN = rhoA * l, IN = rhoA * l * l * l / 12.0 + rhoI * l;
    const double JA = rhoA * a * a * a / 3.0 + rhoI * a;
    Eigen::Matrix3d D = Eigen::Vector3d(mN, mN, IN).asDiagonal();
    Eigen::Matrix2d M = J.transpose() * D * J;
    M(0, 0) += JA;
    return M;
  }
  Eigen::Vector4d rhs(const Eigen::Vector4d& y) const {
    const Eigen::Vector2d q = y.head<2>(), qd = y.tail<2>();
    const double h = 1e-5;
    Eigen::Matrix2d Mdot = Eigen::Matrix2d::Zero();
    Eigen::Vector2d dT;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d p = q, m = q;
      p[k] += h;
      m[k] -= h;
      const Eigen::Matrix2d dM = (mass(p) - mass(m)) / (2 * h);
      Mdot += qd[k] * dM;
      dT[k] = 0.5 * qd.dot(dM * qd);
    }
    const Eigen::Vector2d Q(torque, 0.0);
    const Eigen::Vector2d qdd = mass(q).ldlt().solve(Q - Mdot * qd + dT);
    Eigen::Vector4d out;
    out << qd, qdd;
    return out;
  }
};

}  // namespace

// In the stiff limit (rigidities x 1e4, so deformations are 1e-4 of the flexible case) the
// flexible model's crank angle and sliding coordinate follow the rigid mechanism.
TEST(TranslationalJoint, StiffLimitMatchesRigidSliderCrank) {
  std::vector<std::string> sets{"solver.dt=2e-5", "joint.B.end_stop.enabled=false"};
  for (const char* beam : {"M", "N"})
    for (const char* k : {"EA", "GA"})
      sets.push_back(std::string("beam.") + beam + "." + k + "=1e8");
  sets.push_back("beam.M.EI=1e6");
  sets.push_back("beam.N.EI=1e6");
  const auto b = build(sets);
  RigidSliderCrank rigid;  // the same lengths, densities and torque as the scene
  rigid.a = b->model.beams[0].length;
  rigid.l = b->model.beams[1].length;
  rigid.rhoA = b->model.beams[0].rhoA;
  rigid.rhoI = b->model.beams[0].rhoI;
  rigid.torque = b->model.loads[0].moment;
  ASSERT_EQ(b->model.beams[1].rhoA, rigid.rhoA);
  ASSERT_EQ(b->model.beams[1].rhoI, rigid.rhoI);
  Eigen::Vector4d y(0.0, 4.0, 0.0, 0.0);
  const double dtR = 1e-4;
  double tR = 0.0, worstTheta = 0.0, worstS = 0.0;
  Eigen::VectorXd full(b->model.fullSize);
  run(*b, 1.6, [&](const State& s) {
    if (s.step % 5000 != 0) return;
    while (tR < s.t - 1e-12) {  // RK4 on the rigid model to the same time
      const Eigen::Vector4d k1 = rigid.rhs(y), k2 = rigid.rhs(y + 0.5 * dtR * k1),
                            k3 = rigid.rhs(y + 0.5 * dtR * k2), k4 = rigid.rhs(y + dtR * k3);
      y += dtR / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
      tR += dtR;
    }
    b->dyn->expand(s.q, full);
    const Beam& M = b->model.beams[0];
    const Eigen::Vector2d B = M.reference(M.length) + fieldAt(M, full, M.length).head<2>();
    double theta = std::atan2(B.y(), B.x());
    while (theta < y[0] - M_PI) theta += 2 * M_PI;
    while (theta > y[0] + M_PI) theta -= 2 * M_PI;
    worstTheta = std::max(worstTheta, std::abs(theta - y[0]));
    worstS = std::max(worstS, std::abs(4.0 + s.q[b->model.joints[0].xi] - y[1]));
  });
  EXPECT_GT(std::abs(y[0]), 0.1) << "the crank has turned";
  EXPECT_GT(std::abs(y[1] - 4.0), 0.1) << "the slider has moved";
  // measured 1.6e-4 rad and 5.7e-4: the residual flexibility and the rigid model's
  // finite-difference derivatives
  EXPECT_LT(worstTheta, 1e-3);
  EXPECT_LT(worstS, 5e-3);
}

// Any initial angle alpha between the beams (Eq. 29): M at 0.5 rad, the rail at -0.3 rad.
TEST(TranslationalJoint, WorksAtNonzeroAlpha) {
  const double aM = 0.5, aN = -0.3;
  const Eigen::Vector2d B(4 * std::cos(aM), 4 * std::sin(aM));
  const Eigen::Vector2d eN(std::cos(aN), std::sin(aN));
  const Eigen::Vector2d C = B - 4.0 * eN, D = B + 16.0 * eN;
  auto vec = [](const Eigen::Vector2d& v) {
    return "[" + std::to_string(v.x()) + "," + std::to_string(v.y()) + "]";
  };
  // std::to_string keeps 6 decimals: place the points exactly through --set with 17 digits.
  auto exact = [](const Eigen::Vector2d& v) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "[%.17g,%.17g]", v.x(), v.y());
    return std::string(buf);
  };
  (void)vec;
  const auto b = build({"beam.M.end=" + exact(B), "beam.N.start=" + exact(C),
                        "beam.N.end=" + exact(D), "joint.B.alpha=0.8"});
  double worst = 0.0, moved = 0.0;
  run(*b, 0.6, [&](const State& s) {
    worst = std::max(worst, b->dyn->jointResidual(0, s.q));
    moved = std::max(moved, std::abs(s.q[b->model.joints[0].xi]));
  });
  EXPECT_LT(worst, 1e-13);
  EXPECT_GT(moved, 0.05) << "the slider moves along the inclined rail";
  // A wrong alpha is a located scene error.
  try {
    build({"beam.M.end=" + exact(B), "beam.N.start=" + exact(C), "beam.N.end=" + exact(D),
           "joint.B.alpha=0.3"});
    ADD_FAILURE() << "alpha = 0.3 accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key, "joint.B.alpha");
  }
}

TEST(TranslationalJoint, SceneErrorsAreLocated) {
  auto keyOf = [](const std::vector<std::string>& sets) {
    try {
      build(sets);
    } catch (const SceneError& e) {
      return e.key;
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(keyOf({"beam.M.end=[4.0, 0.5]"}), "joint.B.slider");  // off the rail
  EXPECT_EQ(keyOf({"beam.N.discretization.method=fem"}), "beam.N.discretization.method");
  EXPECT_EQ(keyOf({"joint.B.rail=\"X\""}), "joint.B.rail");
  EXPECT_EQ(keyOf({"joint.B.rail=\"M\""}), "joint.B.rail");
  EXPECT_EQ(keyOf({"joint.B.end_stop.stiffness=-1"}), "joint.B.end_stop.stiffness");
}

// The slider may be an interior point of M (the modified shape function then carries a
// physical value at x_k, the last paragraph of Sec. 3): here x = 3 of 4, so M overhangs the
// rail by 1.
TEST(TranslationalJoint, InteriorSliderPointHoldsToRoundoff) {
  const auto b = build({"joint.B.slider.at=3.0", "joint.B.end_stop.enabled=false"});
  const Joint& j = b->model.joints[0];
  EXPECT_DOUBLE_EQ(j.sliderX, 3.0);
  EXPECT_DOUBLE_EQ(j.railX0, 3.0);
  ASSERT_TRUE(b->model.beams[0].shape->physicalPoint(j.sliderNode).has_value());
  double worst = 0.0, moved = 0.0, work = 0.0, balance = 0.0;
  run(*b, 0.8, [&](const State& s) {
    if (s.step % 20 != 0) return;
    worst = std::max(worst, b->dyn->jointResidual(0, s.q));
    moved = std::max(moved, std::abs(s.q[j.xi]));
    const Observables o = observe(*b->dyn, s);
    work = std::max(work, std::abs(o.work));
    balance = std::max(balance, std::abs(o.total()));
  });
  EXPECT_LT(worst, 1e-13);
  EXPECT_GT(moved, 0.01);
  EXPECT_LT(balance, 5e-3 * work);
}

// The faster impulse split for engaged stops (solver.end_stop_integration = "impulse"): the
// stiff spring is integrated exactly, the slow forces as half kicks, so a contact step is
// second order. Stable for k = 1e8 .. 1e11 at dt = 1e-3, the constraint still exact, and the
// energy balance within 3 % of the work (measured: 0.4 % and 0.6 % through the first contacts,
// 2.2 % over the whole 3 s run, against 0.17 % with sub-steps: the price of second-order
// contact steps, see docs/results/performance.md).
TEST(TranslationalJoint, ImpulseStopIntegrationIsStableAtBaseStep) {
  for (double k : {1e8, 1e11}) {
    const auto b = build(
        {"solver.end_stop_integration=impulse", "joint.B.end_stop.stiffness=" + std::to_string(k)});
    double worst = 0.0, work = 0.0, residual = 0.0;
    std::unique_ptr<Simulator> sim;
    run(
        *b, 1.6,
        [&](const State& s) {
          if (s.step % 10 != 0) return;
          const Observables o = observe(*b->dyn, s);
          worst = std::max(worst, std::abs(o.total()));
          work = std::max(work, std::abs(o.work));
          residual = std::max(residual, o.joints[0].residual);
        },
        &sim);
    EXPECT_FALSE(sim->contacts().empty());
    EXPECT_LT(worst, 3e-2 * work) << "k = " << k;
    EXPECT_LT(residual, 1e-13);
  }
}

// M(q)^-1 as the solve forms it (J7: xi eliminated, a rank-one update of M1's factor, with
// M1^-1's rail columns kept or the rail's block solved; issue 20) solves the exact
// M(q) = J' M_full J as assembled densely (J6): with the paper's
// 9-node rail (columns kept) and with a 300-node rail, too long to keep them (the rail's
// block solved per evaluation instead). Columns of xi, of a rail node near s, and of beam M.
TEST(TranslationalJoint, InverseMassSolvesTheExactMassWithKeptOrSolvedRailColumns) {
  for (const char* nodes : {"9", "300"}) {
    const auto b = build({std::string("beam.N.discretization.nodes=") + nodes});
    const Model& m = b->model;
    // The rail's block holds about its 3 x nodes parameters; kept: block x 2 nodes doubles.
    const long railNodes = m.beams[1].params() / 3;
    ASSERT_EQ(std::string(nodes) == "300",
              3 * railNodes * 2 * railNodes > TranslationalJoint::kRailInverseLimit);
    const Eigen::VectorXd q = randomQ(m, 0.05, 7.3, 5);
    const Eigen::MatrixXd M = b->dyn->generalizedMass(q);
    DynamicsWorkspace ws = b->dyn->workspace();
    const int xi = m.joints[0].xi;
    const int railNode = m.freeIndex[m.beams[1].offset + 3 * (m.beams[1].params() / 3) / 2];
    for (int i : {xi, railNode, 0}) {
      ASSERT_GE(i, 0);
      Eigen::VectorXd z(m.freeSize);
      b->dyn->inverseMassColumn(i, q, z, ws);
      Eigen::VectorXd e = Eigen::VectorXd::Zero(m.freeSize);
      e[i] = 1.0;
      EXPECT_LT((M * z - e).cwiseAbs().maxCoeff(), 1e-10) << nodes << " nodes, column " << i;
    }
  }
}

namespace {

// The paper's joint scene with `remove` taken out and `extra` TOML appended (more beams and
// joints), and `sets` applied.
std::unique_ptr<Built> buildWith(const std::string& extra, const std::string& remove,
                                 const std::vector<std::string>& sets) {
  std::ifstream in(test::scenepath("translational_joint.toml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  if (const std::size_t at = s.find(remove); !remove.empty()) {
    if (at == std::string::npos) throw std::runtime_error("not in the joint scene: " + remove);
    s.erase(at, remove.size());
  }
  auto b = std::make_unique<Built>();
  b->scene = parseScene(s + extra, "translational_joint+.toml", sets);
  b->model = buildModel(b->scene);
  b->dyn = std::make_shared<const Dynamics>(Dynamics::build(b->model));
  return b;
}

}  // namespace

// The solve eliminates each xi and updates the constant M1 = M0 - c m^-1 c' by one rank-one
// term per joint (docs/joint-dynamics.md, J7). Where that could go wrong: two sliders on one
// rail (their terms couple through the rail: a 2 x 2 capacitance), a slider point inside its
// beam (c m^-1 c' widens M1's band there), and a slider beam pinned to its own rail (c and the
// rail in one block of M1). In each, M(q) as implemented is J' M_full J (J by finite
// differences of d(q)) and the solve inverts it.
TEST(TranslationalJoint, InverseMassSolvesTheExactMassWithTwoSlidersOrAPinnedSlider) {
  const std::string secondSlider = R"(
[[beam]]
name = "M2"
start = [12.0, 0.0]
end = [16.0, 0.0]
EA = 1e4
GA = 1e4
EI = 50.0
rhoA = 1.0
rhoI = 0.1
[beam.discretization]
method = "efg"
nodes = 5
support = "2h"
gauss = 3
[[joint]]
name = "B2"
kind = "translational"
slider = { beam = "M2", at = 0.3 }
rail = "N"
alpha = 0.0
)";
  const std::string pinToRail = R"(
[[joint]]
name = "P"
kind = "revolute"
a = { beam = "M", at = "start" }
b = { beam = "N", at = 0.0 }
)";
  const std::string groundPin = R"([[support]]
name = "A"
beam = "M"
at = "start"
fix = ["u", "v"]     # pin
)";
  struct Case {
    const char* name;
    std::string extra, remove;
    std::size_t joints;
  };
  for (const Case& c : {Case{"two sliders", secondSlider, "", 2},
                        Case{"pinned to its rail", pinToRail, groundPin, 1}})
    for (const char* nodes : {"9", "300"})  // the rail's M1^-1 columns kept, or its block solved
      for (const char* mass : {"exact", "constant"}) {
        const std::string name = std::string(c.name) + ", " + nodes + " rail nodes, " + mass;
        const auto b = buildWith(c.extra, c.remove,
                                 {std::string("beam.N.discretization.nodes=") + nodes,
                                  std::string("solver.joint_mass=\"") + mass + "\""});
        const Model& m = b->model;
        ASSERT_EQ(m.joints.size(), c.joints) << name;
        ASSERT_EQ(b->dyn->exactJointMass(), std::string(mass) == "exact") << name;
        Eigen::VectorXd q = randomQ(m, 0.05, 7.3, 6);
        if (m.joints.size() > 1) q[m.joints[1].xi] = -2.1;
        const Eigen::MatrixXd M = b->dyn->generalizedMass(q);
        if (std::string(mass) == "exact") {
          const Eigen::MatrixXd J = jacobianFd(*b->dyn, q);
          const Eigen::MatrixXd ref = J.transpose() * Eigen::MatrixXd(b->dyn->fullMass()) * J;
          EXPECT_LT((M - ref).cwiseAbs().maxCoeff(), 1e-8 * ref.cwiseAbs().maxCoeff()) << name;
        }
        DynamicsWorkspace ws = b->dyn->workspace();
        std::vector<int> columns = {0, m.freeIndex[m.beams[1].offset + 3 * 4 + 1]};
        for (const Joint& j : m.joints) columns.push_back(j.xi);
        for (const Beam& beam : m.beams)  // the u and v of each beam's end node, where free
          for (int p : {3, 2})
            if (const int f = m.freeIndex[beam.offset + beam.params() - p]; f >= 0)
              columns.push_back(f);
        ASSERT_GE(columns.size(), m.joints.size() + 3) << name;
        for (int i : columns) {
          ASSERT_GE(i, 0) << name;
          Eigen::VectorXd z(m.freeSize);
          b->dyn->inverseMassColumn(i, q, z, ws);
          Eigen::VectorXd e = Eigen::VectorXd::Zero(m.freeSize);
          e[i] = 1.0;
          EXPECT_LT((M * z - e).cwiseAbs().maxCoeff(), 1e-10) << name << ", column " << i;
        }
      }
}
