// End-stop contacts as events located inside the constant step (engine/stop_events.cpp,
// docs/joint-dynamics.md "Contact events"): the events are roots of the clearance and of the
// slider's speed to round-off, an impact on a stiff stop is the closed-form oscillator,
// pausing at events changes no result, and the start times converge at RK4's order.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <memory>
#include <vector>

#include "engine/simulator.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

struct Built {
  Model model;
  std::shared_ptr<const Dynamics> dyn;
};

std::unique_ptr<Built> build(const std::vector<std::string>& sets) {
  auto b = std::make_unique<Built>();
  b->model = buildModel(loadScene(test::scenepath("translational_joint.toml"), sets));
  b->dyn = std::make_shared<const Dynamics>(Dynamics::build(b->model));
  return b;
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// The state at each event of a run, with the event.
struct Seen {
  StopEvent event;
  State state;
};

// Runs the joint scene to tEnd, keeping the state at every event.
struct EventRun {
  std::unique_ptr<Built> b;
  std::unique_ptr<Simulator> sim;
  State s;
  std::vector<Seen> seen;

  EventRun(const std::vector<std::string>& sets, double tEnd, bool pause = false) {
    std::vector<std::string> all = sets;
    all.push_back("solver.t_end=" + num(tEnd));
    b = build(all);
    sim = std::make_unique<Simulator>(b->dyn, b->model.solver);
    sim->setEventVisitor([this, pause](const StopEvent& e, const State& at) {
      seen.push_back({e, at});
      return pause;
    });
    s = b->dyn->initialState();
    while (!sim->finished(s))
      if (!sim->advance(s)) ADD_FAILURE() << sim->failure().message;
  }
  const EndStop& stop() const { return *b->dyn->endStop(0); }
  const Seen* first(StopEvent::Kind kind) const {
    for (const Seen& x : seen)
      if (x.event.kind == kind) return &x;
    return nullptr;
  }
};

}  // namespace

// At an engagement the slider is on the gap's boundary (depth within round-off of the rail's
// length), the stop's force is zero and the slider moves in; at the release the same moving
// out; at the peak the slider's speed along the rail is zero (to 1e-12 of the entry speed)
// and the recorded peak force is k times the depth there. The paper scene's first contact
// (4e-5 long) begins and ends inside one base step of 1e-3: found and recorded with it.
TEST(ContactEvents, EventsAreRootsOfTheClearanceAndSpeedToRoundOff) {
  const EventRun r({}, 1.352);
  const EndStop& stop = r.stop();
  const int ix = stop.xi();
  const Seen* engage = r.first(StopEvent::Kind::Engage);
  const Seen* peak = r.first(StopEvent::Kind::Peak);
  const Seen* release = r.first(StopEvent::Kind::Release);
  ASSERT_TRUE(engage && peak && release);
  const Contact& c = r.sim->contacts().at(0);
  const double tol = stop.depthTolerance();
  EXPECT_LE(std::abs(stop.penetration(engage->state.q, c.side)), tol);
  EXPECT_LE(std::abs(stop.force(engage->state.q)), stop.stiffness() * tol);
  const double vIn = c.side * engage->state.qdot[ix];
  EXPECT_GT(vIn, 0.0);
  EXPECT_LE(std::abs(peak->state.qdot[ix]), 1e-12 * vIn);
  EXPECT_DOUBLE_EQ(c.peakForce, stop.stiffness() * stop.penetration(peak->state.q, c.side));
  EXPECT_EQ(c.tPeak, peak->state.t);
  EXPECT_LE(std::abs(stop.penetration(release->state.q, c.side)), tol);
  EXPECT_LT(c.side * release->state.qdot[ix], 0.0);
  EXPECT_EQ(c.tStart, engage->state.t);
  EXPECT_EQ(c.tEnd, release->state.t);
  // Both inside one base step, the one recorded.
  const double dt = r.sim->dt();
  EXPECT_LT(c.tEnd - c.tStart, 0.1 * dt);
  EXPECT_EQ(static_cast<long>(std::ceil(c.tStart / dt)), c.step);
  EXPECT_EQ(static_cast<long>(std::ceil(c.tEnd / dt)), c.step);
  // Every state between events stays on the base grid: the run ends on t_end exactly.
  EXPECT_EQ(r.s.t, 1.352);
}

// An impact on a stiff stop (k = 1e12: omega_stop = 2e6 rad/time against the beams' 393, the
// peak force 1e5 times the other forces on the slider) is, to the order of those ratios, a
// mass m = k / omega^2 on a linear spring: it lasts pi / omega, is deepest at half of it at
// V / omega, leaves at the speed it came in with, and takes the impulse 2 m V. Written here
// from the closed form, against the events the simulator located.
TEST(ContactEvents, AnImpactOnAStiffStopIsTheClosedFormOscillator) {
  const EventRun r({"joint.B.end_stop.stiffness=1e12"}, 1.352);
  const int ix = r.stop().xi();
  const Seen* engage = r.first(StopEvent::Kind::Engage);
  const Seen* release = r.first(StopEvent::Kind::Release);
  ASSERT_TRUE(engage && release);
  const Contact& c = r.sim->contacts().at(0);
  const double k = r.stop().stiffness(), omega = c.omega, m = k / (omega * omega);
  const double V = c.side * engage->state.qdot[ix];
  const double pi = std::acos(-1.0);
  EXPECT_NEAR((c.tEnd - c.tStart) * omega / pi, 1.0, 1e-4);
  EXPECT_NEAR((c.tPeak - c.tStart) * omega / (0.5 * pi), 1.0, 1e-4);
  EXPECT_NEAR(c.peakPenetration * omega / V, 1.0, 1e-4);
  EXPECT_NEAR(-c.side * release->state.qdot[ix] / V, 1.0, 1e-4);
  EXPECT_NEAR(c.impulse / (2.0 * m * V), 1.0, 1e-4);
}

// A visitor that pauses at every event (as `inspect` does) stops the run inside the step
// without counting it, and going on from there gives the run without pauses bit for bit.
TEST(ContactEvents, PausingAtEveryEventChangesNoResult) {
  const EventRun plain({}, 1.375), paused({}, 1.375, true);
  ASSERT_GE(plain.sim->contacts().size(), 3u);
  EXPECT_EQ(plain.s.t, paused.s.t);
  EXPECT_EQ(plain.s.step, paused.s.step);
  EXPECT_EQ(plain.s.q, paused.s.q);
  EXPECT_EQ(plain.s.qdot, paused.s.qdot);
  EXPECT_EQ(plain.s.work, paused.s.work);
  ASSERT_EQ(plain.seen.size(), paused.seen.size());
  for (std::size_t i = 0; i < plain.seen.size(); ++i) {
    EXPECT_EQ(plain.seen[i].state.t, paused.seen[i].state.t);
    // Paused inside base step n (counted as n - 1 steps done).
    const double dt = plain.sim->dt();
    EXPECT_LT(static_cast<double>(paused.seen[i].state.step) * dt, paused.seen[i].state.t);
  }
  const auto& a = plain.sim->contacts();
  const auto& b = paused.sim->contacts();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].tStart, b[i].tStart);
    EXPECT_EQ(a[i].tEnd, b[i].tEnd);
    EXPECT_EQ(a[i].impulse, b[i].impulse);
  }
}

// The first engagement's time converges as dt^4 (RK4's order): errors against dt = 3.125e-5
// at dt = 5e-4, 2.5e-4, 1.25e-4, the observed order between successive halvings at least 3.5.
// (With the gap widened to 2 the slider reaches the stop at t = 0.76 instead of 1.35: half the
// steps; at dt = 1e-3 -> 5e-4 the order is not yet the asymptotic one, docs/joint-dynamics.md.)
TEST(ContactEvents, StartTimeConvergesAtTheOrderOfRk4) {
  auto start = [](double dt) {
    const EventRun r({"solver.dt=" + num(dt), "joint.B.end_stop.gap=2"}, 0.7592);
    return r.sim->contacts().at(0).tStart;
  };
  const double ref = start(3.125e-5);
  std::vector<double> err;
  for (double dt : {5e-4, 2.5e-4, 1.25e-4}) err.push_back(std::abs(start(dt) - ref));
  for (std::size_t i = 1; i < err.size(); ++i)
    EXPECT_GE(std::log2(err[i - 1] / err[i]), 3.5) << err[i - 1] << " -> " << err[i];
}

// The cost of a contact follows the time the stop acts, not its stiffness: the sub-steps per
// engagement of the first contacts are the same within 20 % from k = 1e8 to 1e12 (about 21
// engaged sub-steps and the events' location), where sub-stepping the whole base step at the
// stop's frequency took 100 times more at k = 1e12 than at 1e8.
TEST(ContactEvents, SubStepsPerEngagementDoNotGrowWithStiffness) {
  std::vector<double> perContact;
  for (const char* k : {"1e8", "1e12"}) {
    const EventRun r({std::string("joint.B.end_stop.stiffness=") + k}, 1.376);
    ASSERT_GE(r.sim->contacts().size(), 2u);
    perContact.push_back(static_cast<double>(r.sim->substeps()) /
                         static_cast<double>(r.sim->contacts().size()));
  }
  EXPECT_NEAR(perContact[1] / perContact[0], 1.0, 0.2) << perContact[0] << " " << perContact[1];
  EXPECT_LT(perContact[1], 60.0);
}
