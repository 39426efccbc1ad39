// The engine's parts on their own: the end stop's spring and exact flow, the contact log, who
// owns the model and the dynamics, the one source of the step in use; and two failures the
// simulator must report (a slider that a too-soft stop lets off its rail, an adaptive step that
// underflows).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "engine/end_stop.hpp"
#include "engine/simulator.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

Model jointModel(const std::vector<std::string>& sets = {}) {
  return buildModel(loadScene(test::scenepath("translational_joint.toml"), sets));
}

// Runs to t_end or the first failure; returns whether it completed.
bool runAll(Simulator& sim, State& s) {
  while (!sim.finished(s))
    if (!sim.advance(s)) return false;
  return true;
}

}  // namespace

// f_stop = -dE_stop/dxi on both sides of the rail (the spring's energy and force agree), by
// central differences in the compressed zones, and both vanish in between.
TEST(EndStop, ForceIsMinusTheGradientOfItsEnergy) {
  const Dynamics dyn = Dynamics::build(jointModel());
  const EndStop& stop = *dyn.endStop(0);
  const auto [lo, hi] = stop.bounds();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(dyn.size());
  for (double xi : {lo - 3e-4, hi + 2e-4}) {
    const double h = 1e-7;
    q[stop.xi()] = xi + h;
    const double ep = stop.energy(q);
    q[stop.xi()] = xi - h;
    const double em = stop.energy(q);
    q[stop.xi()] = xi;
    EXPECT_NEAR(stop.force(q), -(ep - em) / (2 * h), 1e-6 * std::abs(stop.force(q)));
    EXPECT_EQ(stop.side(q), xi < lo ? -1 : +1);
    EXPECT_LT(stop.clearance(q), 0.0);
  }
  q[stop.xi()] = 0.5 * (lo + hi);
  EXPECT_EQ(stop.force(q), 0.0);
  EXPECT_EQ(stop.energy(q), 0.0);
  EXPECT_EQ(stop.side(q), 0);
}

// The exact flow of the spring alone: a slider arriving at speed u leaves the gap after half
// a period pi / omega with the speed reversed, the peak force k u / omega recorded, and the
// contact opened and closed at the entry and exit times.
TEST(EndStop, ExactFlowBouncesWithTheHalfPeriodAndPeakForce) {
  const Dynamics dyn = Dynamics::build(jointModel());
  const EndStop& stop = *dyn.endStop(0);
  const double lo = stop.bounds().first, omega = 3e4, u0 = -0.7;
  double xi = lo + 1e-5, u = u0;  // reaches the gap after 1e-5 / 0.7
  ContactLog log;
  log.open.assign(1, -1);
  const double h = 1e-3;
  EXPECT_TRUE(stop.flow(2.0, h, omega, xi, u, &log));
  ASSERT_EQ(log.contacts.size(), 1u);
  const Contact& c = log.contacts[0];
  const double entry = 2.0 + 1e-5 / 0.7, pi = std::acos(-1.0);
  EXPECT_NEAR(c.tStart, entry, 1e-15);
  EXPECT_NEAR(c.tEnd, entry + pi / omega, 1e-12);
  EXPECT_EQ(c.side, -1);
  EXPECT_NEAR(c.peakForce, stop.stiffness() * 0.7 / omega, 1e-9 * c.peakForce);
  EXPECT_EQ(log.open[0], -1);
  EXPECT_NEAR(u, -u0, 1e-12);  // elastic: the speed comes back reversed
  EXPECT_NEAR(xi, lo + 0.7 * (h - (entry - 2.0) - pi / omega), 1e-12);
}

// A step that is redone drops the contacts it recorded and reopens the one that was open.
TEST(ContactLog, TruncateReopensTheContactThatWasOpen) {
  ContactLog log;
  log.open.assign(2, -1);
  log.begin(1, -1, 0.5);
  log.begin(0, +1, 0.6);
  log.end(0, 0.7);
  EXPECT_EQ(log.open[1], 0);
  log.end(1, 0.8);
  log.begin(1, +1, 0.9);
  log.truncate(2);
  ASSERT_EQ(log.contacts.size(), 2u);
  EXPECT_EQ(log.open[0], -1);
  EXPECT_EQ(log.open[1], -1);
  log.contacts[0].tEnd = -1.0;  // as if the redone step had been taken while it was open
  log.truncate(2);
  EXPECT_EQ(log.open[1], 0);
}

// A Dynamics keeps its Model alive: built from a temporary, it evaluates exactly as one built
// from a model the caller keeps (with a borrowed pointer this read freed memory).
TEST(Dynamics, OwnsTheModelItIsBuiltFrom) {
  const Dynamics fromTemporary = Dynamics::build(jointModel());
  const Model kept = jointModel();
  const Dynamics fromKept = Dynamics::build(kept);
  ASSERT_NE(&fromKept.model(), &kept) << "a copy is owned, not the caller's object borrowed";
  Eigen::VectorXd q = Eigen::VectorXd::Constant(kept.freeSize, 1e-3), qd = q, a1, a2;
  a1 = a2 = Eigen::VectorXd::Zero(kept.freeSize);
  DynamicsWorkspace w1 = fromTemporary.workspace(), w2 = fromKept.workspace();
  fromTemporary.acceleration(0.1, 0, q, qd, a1, w1);
  fromKept.acceleration(0.1, 0, q, qd, a2, w2);
  EXPECT_EQ(a1, a2);
  EXPECT_EQ(fromTemporary.model().beams.size(), 2u);
}

// A Simulator keeps its Dynamics alive: one built from a shared Dynamics whose caller's handle
// is then dropped, or from a temporary Dynamics, holds it and steps bit for bit as one whose
// Dynamics the caller keeps (through the contacts: t_end 1.6). With the borrowed reference it
// had, the Dynamics was gone here (freed memory read, and `alive` expired).
TEST(Simulator, SharesTheDynamicsItIsBuiltFrom) {
  const Model m = jointModel({"solver.t_end=1.6"});
  auto handle = std::make_shared<const Dynamics>(Dynamics::build(m));
  const std::weak_ptr<const Dynamics> alive = handle;
  auto fromShared = std::make_unique<Simulator>(handle, m.solver);
  handle.reset();
  ASSERT_FALSE(alive.expired()) << "the Simulator holds its Dynamics";
  EXPECT_EQ(&fromShared->dynamics(), alive.lock().get());
  Simulator fromTemporary(Dynamics::build(m), m.solver);
  const auto kept = std::make_shared<const Dynamics>(Dynamics::build(m));
  Simulator reference(kept, m.solver);
  State a = fromShared->dynamics().initialState(), b = fromTemporary.dynamics().initialState(),
        c = kept->initialState();
  ASSERT_TRUE(runAll(*fromShared, a)) << fromShared->failure().message;
  ASSERT_TRUE(runAll(fromTemporary, b)) << fromTemporary.failure().message;
  ASSERT_TRUE(runAll(reference, c)) << reference.failure().message;
  ASSERT_FALSE(reference.contacts().empty()) << "the run must reach a stop";
  EXPECT_EQ(a.q, c.q);
  EXPECT_EQ(a.qdot, c.qdot);
  EXPECT_EQ(b.q, c.q);
  EXPECT_EQ(b.qdot, c.qdot);
  EXPECT_EQ(fromShared->contacts().size(), reference.contacts().size());
  fromShared.reset();
  EXPECT_TRUE(alive.expired()) << "the last holder releases it";
  EXPECT_THROW(Simulator(std::shared_ptr<const Dynamics>(), m.solver), std::invalid_argument);
}

// With dt = "auto" the simulator's solver settings are the ones in use: dt is the resolved
// step (what run, inspect's banner and 'until' read), still marked as automatic.
TEST(Simulator, SolverSettingsInUseCarryTheResolvedStep) {
  const auto dynamics =
      std::make_shared<const Dynamics>(Dynamics::build(jointModel({"solver.dt=auto"})));
  const Dynamics& dyn = *dynamics;
  const Simulator sim(dynamics, dyn.model().solver);
  EXPECT_TRUE(sim.solver().autoDt);
  EXPECT_EQ(sim.solver().dt, sim.dt());
  EXPECT_NE(sim.solver().dt, dyn.model().solver.dt) << "the scene's value is not the step";
  EXPECT_DOUBLE_EQ(sim.dt(), sim.initialLimit().autoStep());
}

// Issue 19, defect 11: an end stop too soft to hold the slider (k = 1e-300) let it run 1.69
// past the rail's start with the run reported complete. A slider beyond its rail is a solver
// failure, stop or no stop: the message names the joint, the time and how far past.
TEST(JointExtremes, ASliderThatATooSoftStopLetsOffItsRailIsAFailure) {
  const auto dynamics = std::make_shared<const Dynamics>(
      Dynamics::build(jointModel({"joint.B.end_stop.stiffness=1e-300", "solver.t_end=1.5"})));
  const Dynamics& dyn = *dynamics;
  Simulator sim(dynamics, dyn.model().solver);
  State s = dyn.initialState();
  ASSERT_FALSE(runAll(sim, s)) << "the slider ended at s = "
                               << dyn.model().joints[0].railX0 + s.q[dyn.model().joints[0].xi];
  const std::string& m = sim.failure().message;
  EXPECT_NE(m.find("joint 'B': the slider left its rail 'N'"), std::string::npos) << m;
  EXPECT_NE(m.find("past its start"), std::string::npos) << m;
  EXPECT_NE(m.find("end stop"), std::string::npos) << m;
  EXPECT_NE(m.find("at t = "), std::string::npos) << m;
  EXPECT_EQ(m.find("try solver.dt"), std::string::npos) << m;
  const double x = dyn.model().joints[0].railX0 + s.q[dyn.model().joints[0].xi];
  EXPECT_GE(x, -1e-3 * dyn.model().beams[1].length) << "the state kept is the last on the rail";
}

// The stiff stops that hold it (1e6 .. 1e12, JointExtremes.EndStopStiffnessFrom1e6To1e12)
// still complete: the slowest lets the slider 1.6e-3 past the end, within the tolerance.
TEST(JointExtremes, ASoftButHoldingStopStillCompletes) {
  const auto dynamics = std::make_shared<const Dynamics>(
      Dynamics::build(jointModel({"joint.B.end_stop.stiffness=1e6", "solver.t_end=1.4"})));
  const Dynamics& dyn = *dynamics;
  Simulator sim(dynamics, dyn.model().solver);
  State s = dyn.initialState();
  EXPECT_TRUE(runAll(sim, s)) << sim.failure().message;
}

// Issue 19: when the Dormand-Prince step underflows, the advice is about the adaptive pair
// (its tolerances, the system's stiffness), not an RK4 time step.
TEST(Simulator, AdaptiveUnderflowAdvisesOnTolerancesNotAnRk4Step) {
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(
      jointModel({"solver.integrator=dopri5", "solver.rtol=1e-300", "solver.atol=1e-300"})));
  const Dynamics& dyn = *dynamics;
  Simulator sim(dynamics, dyn.model().solver);
  State s = dyn.initialState();
  ASSERT_FALSE(runAll(sim, s));
  const std::string& m = sim.failure().message;
  EXPECT_NE(m.find("the adaptive step size underflowed"), std::string::npos) << m;
  EXPECT_NE(m.find("solver.rtol"), std::string::npos) << m;
  EXPECT_NE(m.find("solver.atol"), std::string::npos) << m;
  EXPECT_NE(m.find("rad/time"), std::string::npos) << "names the stiffness: " << m;
  EXPECT_EQ(m.find("RK4"), std::string::npos) << m;
  EXPECT_EQ(m.find("try solver.dt"), std::string::npos) << m;
  EXPECT_TRUE(std::isnan(sim.failure().suggestedDt));
}
