#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <complex>
#include <new>
#include <numbers>

#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "engine/static_solver.hpp"
#include "engine/strain_energy.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

// Counting allocations: the step must allocate nothing. (GCC cannot see that this operator
// new and delete are a malloc/free pair.)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> gAllocations{0};
std::atomic<bool> gCounting{false};
}  // namespace
void* operator new(std::size_t n) {
  if (gCounting) ++gAllocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace {

// A simply supported beam (pin at x = 0, roller at x = L) for free vibration.
struct SimplySupported {
  double L = 10.0, EA = 1e4, GA = 1e4, EI = 100.0, rhoA = 1.0, rhoI = 0.5;
  ModelSpec spec(ShapeMethod method, int nodes, double dt) const {
    ModelSpec s;
    s.solver.kind = SolverKind::Dynamic;
    s.solver.dt = dt;
    BeamSpec b = test::straightBeam("b", L, 0.0, nodes, method, 2.5, {EA, GA, EI});
    b.rhoA = rhoA;
    b.rhoI = rhoI;
    s.beams.push_back(b);
    s.supports.push_back({0, 0.0, {true, true, false}, "support.0", ""});
    s.supports.push_back({0, L, {false, true, false}, "support.1", ""});
    return s;
  }
  // Timoshenko beam, mode n: (GA k^2 - rhoA w^2)(EI k^2 + GA - rhoI w^2) = GA^2 k^2,
  // k = n pi / L; the lower root is the bending frequency.
  double timoshenko(int n) const {
    const double k = n * std::numbers::pi / L;
    const double B = rhoA * (EI * k * k + GA) + rhoI * GA * k * k;
    const double X =
        (B - std::sqrt(B * B - 4.0 * rhoA * rhoI * GA * EI * std::pow(k, 4))) / (2.0 * rhoA * rhoI);
    return std::sqrt(X);
  }
  double eulerBernoulli(int n) const {
    const double k = n * std::numbers::pi / L;
    return k * k * std::sqrt(EI / rhoA);
  }
};

// Frequency of the free vibration from the zero crossings of the midspan deflection, after a
// small initial deflection in the static shape of a uniform load (mostly mode 1).
double measuredFrequency(ShapeMethod method, int nodes, double dt, int halfPeriods) {
  const SimplySupported p;
  ModelSpec spec = p.spec(method, nodes, dt);
  ModelSpec stat = spec;
  stat.solver.kind = SolverKind::Static;
  stat.solver.linear = true;
  LoadSpec q;
  q.kind = LoadSpec::Kind::Distributed;
  q.q = {0.0, -1.0};
  stat.loads.push_back(q);
  const Model sm = Model::build(stat);
  const StaticResult shape = solveStatic(sm);
  const Model m = Model::build(spec);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
  const Dynamics& dyn = *dynamics;
  State s = dyn.initialState();
  const double scale = 1e-4 * p.L / std::abs(fieldAt(sm.beams[0], shape.d, p.L / 2)[1]);
  for (int i = 0; i < m.fullSize; ++i)
    if (m.freeIndex[i] >= 0) s.q[m.freeIndex[i]] = scale * shape.d[i];
  spec.solver.tEnd = 1e9;
  Simulator sim(dynamics, spec.solver);
  Eigen::VectorXd full(m.fullSize);
  auto midspan = [&] {
    dyn.expand(s.q, full);
    return fieldAt(m.beams[0], full, p.L / 2)[1];
  };
  std::vector<double> crossings;
  double prev = midspan(), tPrev = 0.0;
  while (static_cast<int>(crossings.size()) < halfPeriods + 1) {
    if (!sim.advance(s)) {
      ADD_FAILURE() << sim.failure().message;
      return NAN;
    }
    const double v = midspan();
    if ((prev < 0.0) != (v < 0.0)) crossings.push_back(tPrev + dt * prev / (prev - v));
    prev = v;
    tPrev = s.t;
  }
  const double period = 2.0 * (crossings.back() - crossings.front()) / halfPeriods;
  return 2.0 * std::numbers::pi / period;
}

}  // namespace

// Small-amplitude free vibration of a simply supported beam reproduces the closed-form first
// bending frequency of the Timoshenko beam (2.4 % below Euler-Bernoulli here, from rotary
// inertia rhoI = 0.5 and shear). Tolerance 0.3 %: the discretisation error at these node
// counts, far below the Timoshenko correction, which the test therefore resolves.
TEST(FreeVibration, SimplySupportedBendingFrequencyMatchesTimoshenko) {
  const SimplySupported p;
  const double wT = p.timoshenko(1), wEB = p.eulerBernoulli(1);
  ASSERT_GT(1.0 - wT / wEB, 0.02);
  for (auto [method, nodes] : {std::pair{ShapeMethod::Efg, 41}, std::pair{ShapeMethod::Fem, 81}}) {
    const double w = measuredFrequency(method, nodes, 5e-4, 6);
    EXPECT_NEAR(w / wT, 1.0, 3e-3) << "method " << int(method) << " w = " << w << " Timoshenko "
                                   << wT << " Euler-Bernoulli " << wEB;
  }
}

// RK4 on a linear mode y' = i w y multiplies the modal energy by |R(i w dt)|^2 per step,
// R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24: the energy decay of a free vibration in one exact
// discrete eigenmode is exactly that.
TEST(Rk4, EnergyDecayOfAModeIsTheStabilityFunction) {
  const SimplySupported p;
  ModelSpec spec = p.spec(ShapeMethod::Fem, 11, 0.0);
  const Model m = Model::build(spec);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
  const Dynamics& dyn = *dynamics;
  // Discrete eigenmodes of K0 x = w^2 M x on the free unknowns.
  const Eigen::MatrixXd K = test::freeStiffness(m);
  const Eigen::MatrixXd M = dyn.generalizedMass(Eigen::VectorXd::Zero(m.freeSize));
  const test::Modes eig = test::generalizedModes(K, M);
  const int mode = m.freeSize - 3;  // a high mode, so that the decay is measurable
  const double w = std::sqrt(eig.values[mode]);
  const double dt = 0.8 / w;
  spec.solver.dt = dt;
  spec.solver.tEnd = 1e9;
  Simulator sim(dynamics, spec.solver);
  State s = dyn.initialState();
  s.q = 1e-7 * eig.vectors.col(mode);  // tiny: the nonlinear terms are O(1e-14)
  const double E0 = dyn.kineticEnergy(s.q, s.qdot) + dyn.potentialEnergy(s.q);
  const int steps = 400;
  for (int k = 0; k < steps; ++k) ASSERT_TRUE(sim.advance(s));
  const double E = dyn.kineticEnergy(s.q, s.qdot) + dyn.potentialEnergy(s.q);
  const std::complex<double> z(0.0, w * dt);
  const double R2 = std::norm(1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0);
  EXPECT_NEAR(E / E0, std::pow(R2, steps), 1e-6) << "predicted " << std::pow(R2, steps);
  EXPECT_LT(E / E0, 0.99);  // the decay is real: 1 - y^6/72 per step at y = 0.8
}

// A beam turned rigidly through several full turns stores no strain energy; its kinetic energy
// and angular momentum are those of a rigid body, J w^2 / 2 and J w.
TEST(RigidRotation, StoresNoStrainEnergyAtAnyAngle) {
  ModelSpec spec;
  spec.solver.kind = SolverKind::Dynamic;
  BeamSpec b = test::straightBeam("b", 10.0, 0.3, 11, ShapeMethod::Efg, 5.0, {1e4, 1e4, 100.0});
  b.start = {2.0, 1.0};
  b.end = b.start + 10.0 * Eigen::Vector2d(std::cos(0.3), std::sin(0.3));
  b.rhoA = 1.0;
  b.rhoI = 10.0;
  spec.beams.push_back(b);
  const Model m = Model::build(spec);
  const Dynamics dyn = Dynamics::build(m);
  const double omega = 1.7;
  // J about the origin: integral rhoA |X|^2 dx + rhoI L.
  double J = 10.0 * 10.0;
  for (int k = 0; k < 10000; ++k) {
    const double x = 10.0 * (k + 0.5) / 10000;
    J += 1e-3 * m.beams[0].reference(x).squaredNorm();
  }
  for (double theta : {0.5, 2.0 * std::numbers::pi, 7.5, 4.0 * std::numbers::pi + 1.0, 20.0}) {
    State s = dyn.initialState();
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(theta).toRotationMatrix();
    const Eigen::Matrix2d Rd =
        omega * Eigen::Rotation2Dd(theta + std::numbers::pi / 2).toRotationMatrix();
    const Beam& beam = m.beams[0];
    for (int i = 0; i < beam.nodes(); ++i) {
      const Eigen::Vector2d X = beam.reference(beam.shape->parameterPoint(i));
      s.q.segment<2>(3 * i) = R * X - X;
      s.q[3 * i + 2] = theta;
      s.qdot.segment<2>(3 * i) = Rd * X;
      s.qdot[3 * i + 2] = omega;
    }
    const Observables o = observe(dyn, s);
    EXPECT_LT(o.strain, 1e-18 * o.kinetic) << "theta = " << theta;
    EXPECT_NEAR(o.kinetic, 0.5 * J * omega * omega, 1e-6 * o.kinetic) << "theta = " << theta;
    EXPECT_NEAR(o.angularMomentum, J * omega, 1e-6 * J * omega) << "theta = " << theta;
  }
}

// A time step far above the RK4 limit is detected: the run stops with the time, the step and
// a suggested dt below the limit, and the state is the last good one.
TEST(Simulator, BlowUpIsDetectedWithASuggestedStep) {
  const SimplySupported p;
  ModelSpec spec = p.spec(ShapeMethod::Efg, 21, 0.05);
  spec.solver.tEnd = 100.0;
  LoadSpec l;
  l.at = 5.0;
  l.force = {0.0, -1.0};
  spec.loads.push_back(l);
  const Model m = Model::build(spec);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
  const Dynamics& dyn = *dynamics;
  Simulator sim(dynamics, m.solver);
  State s = dyn.initialState();
  bool ok = true;
  while (ok && !sim.finished(s)) ok = sim.advance(s);
  ASSERT_FALSE(ok);
  const StepFailure& f = sim.failure();
  EXPECT_TRUE(s.q.allFinite());
  EXPECT_EQ(f.step, s.step);
  EXPECT_LT(f.suggestedDt, 0.05);
  EXPECT_GT(f.suggestedDt, 0.0);
  EXPECT_NE(f.message.find("try solver.dt"), std::string::npos) << f.message;
  // and the suggestion is stable
  ModelSpec again = spec;
  again.solver.dt = f.suggestedDt;
  again.solver.tEnd = 200 * f.suggestedDt;
  const Model m2 = Model::build(again);
  const auto dynamics2 = std::make_shared<const Dynamics>(Dynamics::build(m2));
  const Dynamics& dyn2 = *dynamics2;
  Simulator sim2(dynamics2, m2.solver);
  State s2 = dyn2.initialState();
  while (!sim2.finished(s2)) ASSERT_TRUE(sim2.advance(s2)) << sim2.failure().message;
}

TEST(Simulator, StepAllocatesNothing) {
  for (auto integrator : {SolverSpec::Integrator::Rk4, SolverSpec::Integrator::DormandPrince54,
                          SolverSpec::Integrator::GeneralizedAlpha}) {
    const SimplySupported p;
    ModelSpec spec = p.spec(ShapeMethod::Efg, 21, 1e-3);
    spec.solver.integrator = integrator;
    spec.solver.tEnd = 10.0;
    LoadSpec l;
    l.at = 5.0;
    l.force = {0.0, -1.0};
    l.history.kind = LoadHistory::Kind::Pulse;
    l.history.end = 0.0105;
    spec.loads.push_back(l);
    const Model m = Model::build(spec);
    const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
    const Dynamics& dyn = *dynamics;
    Simulator sim(dynamics, m.solver);
    State s = dyn.initialState();
    ASSERT_TRUE(sim.advance(s));  // first step outside the window
    gAllocations = 0;
    gCounting = true;
    for (int k = 0; k < 50; ++k) sim.advance(s);  // crosses the pulse's end
    gCounting = false;
    EXPECT_EQ(gAllocations.load(), 0) << "integrator " << int(integrator);
  }
}

// The same across end-stop contacts located as events (engine/stop_events.cpp): the pieces,
// trial integrations and the contact log's records allocate nothing (the log has room); and
// generalized-alpha's steps cut where a stop engages or releases, with their Newton
// iterations and refactorizations.
TEST(Simulator, StepAcrossContactEventsAllocatesNothing) {
  for (const char* integrator : {"rk4", "generalized_alpha"}) {
    const Model m = buildModel(loadScene(test::scenepath("translational_joint.toml"),
                                         {std::string("solver.integrator=") + integrator}));
    const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
    Simulator sim(dynamics, m.solver);
    State s = dynamics->initialState();
    while (s.t < 1.345) ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    gAllocations = 0;
    gCounting = true;
    for (int k = 0; k < 30; ++k) sim.advance(s);  // the first four engagements
    gCounting = false;
    EXPECT_EQ(gAllocations.load(), 0) << integrator;
    // The window crosses contacts (four with RK4's located events; generalized-alpha at dt =
    // 1e-3 does not resolve the stop's oscillation and bounces differently: three).
    EXPECT_GE(sim.contacts().size(), std::string(integrator) == "rk4" ? 4u : 3u) << integrator;
  }
}

// The adaptive Dormand-Prince pair converges to the RK4 reference as its tolerance tightens.
TEST(Simulator, AdaptivePairAgreesWithRk4) {
  const SimplySupported p;
  ModelSpec spec = p.spec(ShapeMethod::Efg, 21, 5e-4);
  spec.solver.tEnd = 3.0;
  LoadSpec l;
  l.at = 3.0;
  l.force = {0.0, -20.0};
  l.moment = 5.0;
  l.history.kind = LoadHistory::Kind::Pulse;
  l.history.end = 1.0;
  spec.loads.push_back(l);
  auto run = [&](SolverSpec::Integrator integ, double rtol, double dt) {
    ModelSpec sp = spec;
    sp.solver.integrator = integ;
    sp.solver.rtol = rtol;
    sp.solver.atol = rtol * 1e-3;
    sp.solver.dt = dt;
    const Model m = Model::build(sp);
    const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
    const Dynamics& dyn = *dynamics;
    Simulator sim(dynamics, m.solver);
    State s = dyn.initialState();
    while (!sim.finished(s)) EXPECT_TRUE(sim.advance(s));
    EXPECT_DOUBLE_EQ(s.t, 3.0);
    return s.q;
  };
  // Reference: RK4 at a step 4 times below the test's (its error is ~256 times smaller).
  const Eigen::VectorXd ref = run(SolverSpec::Integrator::Rk4, 0.0, 1.25e-4);
  const double scale = ref.cwiseAbs().maxCoeff();
  const double eLoose =
      (run(SolverSpec::Integrator::DormandPrince54, 1e-5, 1e-3) - ref).cwiseAbs().maxCoeff() /
      scale;
  const double eTight =
      (run(SolverSpec::Integrator::DormandPrince54, 1e-8, 1e-3) - ref).cwiseAbs().maxCoeff() /
      scale;
  EXPECT_LT(eTight, 1e-6);
  EXPECT_LT(eTight, 0.1 * eLoose) << "the error follows the tolerance";
  EXPECT_LT(eLoose, 1e-3);
}

// Lagrange multipliers in dynamics: the constraint rows hold to round-off all along.
TEST(Simulator, LagrangeConstraintsHoldInDynamics) {
  const SimplySupported p;
  ModelSpec spec = p.spec(ShapeMethod::Efg, 21, 1e-3);
  spec.beams[0].disc.boundary = BoundaryMethod::Lagrange;
  spec.solver.tEnd = 2.0;
  LoadSpec l;
  l.at = 6.0;
  l.force = {3.0, -50.0};
  spec.loads.push_back(l);
  const Model m = Model::build(spec);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(m));
  const Dynamics& dyn = *dynamics;
  Simulator sim(dynamics, m.solver);
  State s = dyn.initialState();
  Eigen::VectorXd full(m.fullSize);
  double worst = 0.0, vmax = 0.0;
  while (!sim.finished(s)) {
    ASSERT_TRUE(sim.advance(s));
    dyn.expand(s.q, full);
    vmax = std::max(vmax, std::abs(fieldAt(m.beams[0], full, 5.0)[1]));
    worst = std::max({worst, fieldAt(m.beams[0], full, 0.0).head<2>().cwiseAbs().maxCoeff(),
                      std::abs(fieldAt(m.beams[0], full, p.L)[1])});
  }
  EXPECT_GT(vmax, 1e-2);
  EXPECT_LT(worst, 1e-13);
}
