// The inspect session's promises (tools/inspect): checkpoints and stepping back restore a run
// bit for bit, including the sliding coordinate and the contact records; `set` keeps the state
// where the coordinates keep their meaning and restarts where they do not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/observables.hpp"
#include "test_support.hpp"
#include "tools/common/history_writer.hpp"
#include "tools/inspect/session.hpp"
#include "tools/inspect/state_report.hpp"

namespace efgsim {
namespace {

namespace fs = std::filesystem;

bool sameBits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void expectSameState(const State& a, const State& b) {
  EXPECT_TRUE(sameBits(a.t, b.t)) << a.t << " vs " << b.t;
  EXPECT_EQ(a.step, b.step);
  EXPECT_TRUE(sameBits(a.q, b.q));
  EXPECT_TRUE(sameBits(a.qdot, b.qdot));
  EXPECT_TRUE(sameBits(a.work, b.work));
}

void expectSameContacts(const std::vector<Contact>& a, const std::vector<Contact>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].side, b[k].side);
    EXPECT_TRUE(sameBits(a[k].tStart, b[k].tStart));
    EXPECT_TRUE(sameBits(a[k].tEnd, b[k].tEnd));
    EXPECT_TRUE(sameBits(a[k].peakForce, b[k].peakForce));
    EXPECT_TRUE(sameBits(a[k].peakPenetration, b[k].peakPenetration));
    EXPECT_TRUE(sameBits(a[k].tPeak, b[k].tPeak));
    EXPECT_TRUE(sameBits(a[k].impulse, b[k].impulse));
    EXPECT_EQ(a[k].step, b[k].step);
    EXPECT_TRUE(sameBits(a[k].omega, b[k].omega));
  }
}

std::string tempFile(const std::string& name) {
  return (fs::path(testing::TempDir()) / ("efgsim_inspect_" + name)).string();
}

// Steps until the joint's stop is engaged at the end of a step (a contact is open).
void stepUntilEngaged(InspectSession& s) {
  for (int k = 0; k < 5000 && s.dynamics().stopSide(0, s.state().q) == 0; ++k)
    ASSERT_EQ(s.step(1).steps, 1);
  ASSERT_NE(s.dynamics().stopSide(0, s.state().q), 0) << "no engagement within 5000 steps";
}

TEST(InspectSession, CheckpointRestoresAnEngagedJointBitForBit) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  stepUntilEngaged(s);
  const std::string file = tempFile("engaged.json");
  s.save(file);
  const State saved = s.state();
  const std::size_t open = s.simulator().contacts().size();
  ASSERT_GT(open, 0u);
  ASSERT_LT(s.simulator().contacts().back().tEnd, 0.0)
      << "the checkpoint should hold an open contact";
  s.step(400);  // through the rest of the engagement and beyond
  const State later = s.state();
  const std::vector<Contact> contacts = s.simulator().contacts();
  ASSERT_GT(later.t, saved.t);

  // A fresh session (as after a restart of efgsim) loads it and repeats the same 400 steps.
  InspectSession fresh(test::scenepath("translational_joint.toml"), {}, nullptr);
  fresh.load(file);
  expectSameState(fresh.state(), saved);
  EXPECT_EQ(fresh.simulator().contacts().size(), open);
  EXPECT_EQ(fresh.dynamics().stopSide(0, fresh.state().q), s.dynamics().stopSide(0, saved.q));
  fresh.step(400);
  expectSameState(fresh.state(), later);
  expectSameContacts(fresh.simulator().contacts(), contacts);
  fs::remove(file);
}

TEST(InspectSession, BackReturnsToEarlierStatesAndReplaysThemExactly) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  s.until(1.3);
  const State a = s.state();
  const std::vector<Contact> c0 = s.simulator().contacts();
  s.step(150);  // across the first contact (t = 1.35)
  const State b = s.state();
  const std::vector<Contact> c1 = s.simulator().contacts();
  ASSERT_GT(c1.size(), c0.size());
  EXPECT_EQ(s.back(150), 150);
  expectSameState(s.state(), a);
  expectSameContacts(s.simulator().contacts(), c0);
  s.step(150);
  expectSameState(s.state(), b);
  expectSameContacts(s.simulator().contacts(), c1);
  EXPECT_THROW(s.back(s.historySize() + 1), CommandError);
}

TEST(InspectSession, SetKeepsTheStateUnlessTheDiscretizationChanges) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  InspectSession reference(test::scenepath("translational_joint.toml"), {}, nullptr);
  s.until(0.5);
  reference.until(0.5);
  const State before = s.state();
  // A load change keeps the state and acts from here on.
  const std::string msg = s.set("load.torque.moment", "80");
  EXPECT_NE(msg.find("kept the state"), std::string::npos) << msg;
  expectSameState(s.state(), before);
  s.step(100);
  reference.step(100);
  EXPECT_EQ(s.state().t, reference.state().t);
  EXPECT_FALSE(sameBits(s.state().q, reference.state().q)) << "the new torque had no effect";
  // A new dt continues from the current time in steps of the new size.
  const double t0 = s.state().t;
  s.set("solver.dt", "5e-4");
  s.step(2);
  EXPECT_NEAR(s.state().t, t0 + 1e-3, 1e-12);
  // dt = "auto" resolves to the simulator's step and continues from the current time too.
  const double t1 = s.state().t;
  s.set("solver.dt", "\"auto\"");
  EXPECT_GT(s.simulator().dt(), 1e-3);
  s.step(1);
  EXPECT_NEAR(s.state().t, t1 + s.simulator().dt(), 1e-12);
  // A bad path changes nothing.
  const State kept = s.state();
  EXPECT_THROW(s.set("load.torque.momnet", "1"), SceneError);
  EXPECT_THROW(s.set("beam.M.EI", "-1"), SceneError);
  expectSameState(s.state(), kept);
  // New nodes give the parameters another meaning: the session restarts at t = 0.
  const std::string re = s.set("beam.N.discretization.nodes", "11");
  EXPECT_NE(re.find("restarted at t = 0"), std::string::npos) << re;
  EXPECT_EQ(s.state().t, 0.0);
  EXPECT_EQ(s.historySize(), 0);
}

TEST(InspectSession, LoadRebuildsTheCheckpointsOwnScene) {
  InspectSession a(test::scenepath("translational_joint.toml"), {"load.torque.moment=70"}, nullptr);
  a.until(0.2);
  const std::string file = tempFile("rebuild.json");
  a.save(file);
  a.step(100);
  InspectSession b(test::scenepath("translational_joint.toml"), {}, nullptr);
  const std::string msg = b.load(file);
  EXPECT_NE(msg.find("rebuilt the model"), std::string::npos) << msg;
  EXPECT_EQ(b.sets(), a.sets());
  b.step(100);
  expectSameState(b.state(), a.state());
  fs::remove(file);
}

TEST(InspectSession, ABrokenCheckpointIsRefusedAndChangesNothing) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  s.step(10);
  const State before = s.state();
  const std::string file = tempFile("broken.json");
  s.save(file);
  std::string text;
  {
    std::ifstream in(file);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Truncated in the middle, as after a crash of whatever copied it.
  std::ofstream(file) << text.substr(0, text.size() / 2);
  EXPECT_THROW(s.load(file), CheckpointError);
  std::ofstream(file) << "{\"format\": \"something else\"}";
  EXPECT_THROW(s.load(file), CheckpointError);
  EXPECT_THROW(s.load(tempFile("missing.json")), CheckpointError);
  expectSameState(s.state(), before);
  fs::remove(file);
}

TEST(InspectSession, UntilContactStopsAtTheFirstEngagement) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  const RunResult r = s.untilContact();
  ASSERT_FALSE(r.failed);
  EXPECT_TRUE(r.atEvent);
  ASSERT_EQ(s.simulator().contacts().size(), 1u);
  const Contact& c = s.simulator().contacts()[0];
  // The reconstructed scene's first contact (docs/results/translational_joint.md): 1.3499.
  EXPECT_NEAR(c.tStart, 1.3499, 2e-4);
  // The state is the one at the engagement's instant, inside the step it began in.
  EXPECT_TRUE(sameBits(c.tStart, s.state().t)) << c.tStart << " vs " << s.state().t;
  EXPECT_EQ(c.step, s.state().step + 1);
  EXPECT_NE(r.message.find("contact 1: joint 'B' engaged at the rail's start at t = " +
                           fmt::format("{:.9f}", c.tStart)),
            std::string::npos)
      << r.message;
}

// The stop's clearance s - g (the slider's distance from the gap's boundary, s = x_B^N + xi on
// the rail) and its force at the state.
struct StopAt {
  double clearance, force, xiDot;
};
StopAt stopAt(const InspectSession& s) {
  const EndStop* stop = s.dynamics().endStop(0);
  const Observables ob = observe(s.dynamics(), s.state());
  return {stop->clearance(s.state().q), ob.joints[0].stopForce, ob.joints[0].xiDot};
}

std::string jointContact(const InspectSession& s) {
  return nlohmann::json::parse(stateJson(s))["joints"][0]["contact"].get<std::string>();
}

// until contact, peak, release: the state at each event of the first engagement, located
// inside the step (docs/inspect.md). At the engagement the slider is on the gap's boundary
// (clearance 0 to round-off: a few ulps of the coordinates, below 1e-12 of the gap g = 1e-3)
// and the spring k = 1e9 pushes with k |clearance|, nothing; at the deepest point the force
// is the contact's peak force and the slider is at rest along the rail; at the release it is
// back on the boundary, moving out.
TEST(InspectSession, UntilContactPeakAndReleaseStopAtTheEventsInstants) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  const double gap = 1e-3, k = 1e9;
  ASSERT_FALSE(s.untilContact().failed);
  const StopAt in = stopAt(s);
  EXPECT_LT(std::abs(in.clearance), 1e-12 * gap) << in.clearance;
  EXPECT_LE(std::abs(in.force), k * 1e-12 * gap) << in.force;
  EXPECT_LT(in.xiDot, 0.0) << "moving into the rail's start stop";
  EXPECT_EQ(jointContact(s), "engaging");
  EXPECT_NE(stateTable(s).find("joint B.contact        engaging"), std::string::npos)
      << stateTable(s);

  const RunResult peak = s.untilPeak();
  ASSERT_FALSE(peak.failed);
  ASSERT_EQ(s.simulator().contacts().size(), 1u) << "the peak of the first contact";
  const Contact& c = s.simulator().contacts()[0];
  EXPECT_TRUE(sameBits(c.tPeak, s.state().t)) << c.tPeak << " vs " << s.state().t;
  const StopAt deep = stopAt(s);
  EXPECT_NEAR(std::abs(deep.force), c.peakForce, 1e-12 * c.peakForce);
  EXPECT_NEAR(c.peakForce, k * c.peakPenetration, 1e-12 * c.peakForce);
  EXPECT_LT(std::abs(deep.xiDot), 1e-9 * std::abs(in.xiDot)) << deep.xiDot;
  EXPECT_NE(peak.message.find("deepest"), std::string::npos) << peak.message;

  const RunResult out = s.untilRelease();
  ASSERT_FALSE(out.failed);
  ASSERT_EQ(s.simulator().contacts().size(), 1u) << "the release of the first contact";
  const Contact& e = s.simulator().contacts()[0];
  EXPECT_TRUE(sameBits(e.tEnd, s.state().t)) << e.tEnd << " vs " << s.state().t;
  EXPECT_GT(e.tEnd, e.tPeak);
  // The spring's half period: a half-sine force, its integral 2 F T / pi (cli_test's summary
  // test measures the same to 3e-4 on every contact of the cluster).
  const double T = e.tEnd - e.tStart;
  EXPECT_NEAR(e.impulse, 2.0 * e.peakForce * T / std::acos(-1.0), 1e-3 * e.impulse);
  const StopAt gone = stopAt(s);
  EXPECT_LT(std::abs(gone.clearance), 1e-12 * gap) << gone.clearance;
  EXPECT_GT(gone.xiDot, 0.0) << "moving out of the rail's start stop";
  EXPECT_EQ(jointContact(s), "releasing");
  EXPECT_NE(out.message.find("released"), std::string::npos) << out.message;
  // One more step: on the grid again, the contact over.
  s.step(1);
  EXPECT_EQ(jointContact(s), "free");
}

// A state paused at an event is a state like any other: a checkpoint of it continues the run bit
// for bit, and `back` returns to it and replays the same steps.
TEST(InspectSession, AStatePausedAtAnEventSavesAndStepsBackExactly) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  ASSERT_FALSE(s.untilContact().failed);
  const State paused = s.state();
  const std::vector<Contact> atPause = s.simulator().contacts();
  const std::string file = tempFile("paused.json");
  s.save(file);
  s.step(200);
  const State later = s.state();
  const std::vector<Contact> contacts = s.simulator().contacts();
  ASSERT_GT(contacts.size(), 0u);

  InspectSession fresh(test::scenepath("translational_joint.toml"), {}, nullptr);
  fresh.load(file);
  expectSameState(fresh.state(), paused);
  EXPECT_EQ(jointContact(fresh), "engaging");
  fresh.step(200);
  expectSameState(fresh.state(), later);
  expectSameContacts(fresh.simulator().contacts(), contacts);

  EXPECT_EQ(s.back(200), 200);
  expectSameState(s.state(), paused);
  expectSameContacts(s.simulator().contacts(), atPause);
  s.step(200);
  expectSameState(s.state(), later);
  expectSameContacts(s.simulator().contacts(), contacts);
  fs::remove(file);
}

// A checkpoint at each kind of event (its t a contact's start, deepest point or end, inside a
// step) loads and continues bit for bit as the session it was saved from.
TEST(InspectSession, ACheckpointAtEachEventLoadsAndContinues) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  int round = 0;
  for (auto until :
       {&InspectSession::untilContact, &InspectSession::untilPeak, &InspectSession::untilRelease}) {
    const char* const names[] = {"contact", "peak", "release"};
    SCOPED_TRACE(names[round++]);
    ASSERT_TRUE((s.*until)().atEvent);
    const std::string file = tempFile("event.json");
    s.save(file);
    InspectSession fresh(test::scenepath("translational_joint.toml"), {}, nullptr);
    ASSERT_NO_THROW(fresh.load(file));
    expectSameState(fresh.state(), s.state());
    EXPECT_EQ(jointContact(fresh), jointContact(s));
    fresh.step(50);
    s.step(50);  // on to later contacts, whose next event the next round stops at
    expectSameState(fresh.state(), s.state());
    expectSameContacts(fresh.simulator().contacts(), s.simulator().contacts());
    fs::remove(file);
  }
}

// `back` to a state paused at a contact's deepest point replays the same steps.
TEST(InspectSession, BackToAStatePausedAtAPeakReplaysExactly) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  ASSERT_FALSE(s.untilContact().failed);
  ASSERT_TRUE(s.untilPeak().atEvent);
  const State peak = s.state();
  s.step(100);
  const State later = s.state();
  const std::vector<Contact> contacts = s.simulator().contacts();
  ASSERT_EQ(s.back(100), 100);
  expectSameState(s.state(), peak);
  s.step(100);
  expectSameState(s.state(), later);
  expectSameContacts(s.simulator().contacts(), contacts);
}

// Pausing at the events changes no step: after until contact, peak and release the run goes on
// to the same grid point, and 200 steps later it is bit for bit the run that never paused.
TEST(InspectSession, PausingAtTheEventsChangesNoStep) {
  InspectSession paused(test::scenepath("translational_joint.toml"), {}, nullptr);
  InspectSession straight(test::scenepath("translational_joint.toml"), {}, nullptr);
  ASSERT_FALSE(paused.untilContact().failed);
  ASSERT_FALSE(paused.untilPeak().failed);
  ASSERT_FALSE(paused.untilRelease().failed);
  const long step = paused.state().step;
  paused.step(1);
  EXPECT_EQ(paused.state().step, step + 1);
  straight.step(step + 1);
  expectSameState(paused.state(), straight.state());
  paused.step(200);
  straight.step(200);
  expectSameState(paused.state(), straight.state());
  expectSameContacts(paused.simulator().contacts(), straight.simulator().contacts());
}

// Without end stops there are no events to wait for.
TEST(InspectSession, UntilAnEventNeedsAnEndStop) {
  InspectSession s(test::scenepath("flying_spaghetti.toml"), {}, nullptr);
  EXPECT_THROW(s.untilContact(), CommandError);
  EXPECT_THROW(s.untilPeak(), CommandError);
  EXPECT_THROW(s.untilRelease(), CommandError);
  EXPECT_EQ(s.state().step, 0);
}

// `back` to a state from before `set solver.dt` continues in steps of the current dt, exactly as
// if the `set` had been made at that state (the restored memo had the old grid: step 1 after
// back went from t = 0.009 to 0.020, 11 ms, above the 6.9 ms stability limit).
TEST(InspectSession, BackAcrossASetOfTheStepTakesTheStepOfTheCurrentDt) {
  for (const std::string value : {"0.002", "5e-4", "\"auto\""}) {
    InspectSession a(test::scenepath("flying_spaghetti.toml"), {}, nullptr);
    a.step(10);
    a.set("solver.dt", value);
    ASSERT_EQ(a.back(1), 1);
    const double t9 = a.state().t;
    a.step(1);
    // The same set made at the state back returned to.
    InspectSession b(test::scenepath("flying_spaghetti.toml"), {}, nullptr);
    b.step(9);
    b.set("solver.dt", value);
    b.step(1);
    EXPECT_TRUE(sameBits(a.state().t, t9 + a.simulator().dt())) << value << ": t = " << a.state().t;
    expectSameState(a.state(), b.state());
    SimulatorMemo ma, mb;
    a.simulator().save(ma);
    b.simulator().save(mb);
    EXPECT_TRUE(sameBits(ma.tBase, mb.tBase)) << value;
    EXPECT_EQ(ma.stepBase, mb.stepBase) << value;
    EXPECT_TRUE(sameBits(ma.energy0, mb.energy0)) << value;
    // And on: 200 more steps stay bit for bit together.
    a.step(200);
    b.step(200);
    expectSameState(a.state(), b.state());
  }
}

// The same across a change of integrator: the adaptive pair starts its proposal at the current
// dt (the restored memo had the proposal of the old RK4 step, 1e-3).
TEST(InspectSession, BackAcrossASetOfTheIntegratorStartsTheCurrentOne) {
  InspectSession a(test::scenepath("flying_spaghetti.toml"), {}, nullptr);
  a.step(10);
  a.set("solver.dt", "5e-4");
  a.set("solver.integrator", "\"dopri5\"");
  a.step(5);
  a.back(8);
  InspectSession b(test::scenepath("flying_spaghetti.toml"), {}, nullptr);
  b.step(7);
  b.set("solver.dt", "5e-4");
  b.set("solver.integrator", "\"dopri5\"");
  SimulatorMemo ma, mb;
  a.simulator().save(ma);
  b.simulator().save(mb);
  EXPECT_EQ(ma.h, 5e-4);
  EXPECT_TRUE(sameBits(ma.h, mb.h));
  EXPECT_EQ(ma.started, mb.started);
  a.step(3);
  b.step(3);
  expectSameState(a.state(), b.state());
}

// After `set` of a stiffness the energy check compares with the new model's energy: EI x 200 at
// t = 3 on the flying spaghetti raised E_strain of the same q from 133 to 24459, and the old
// reference (E = 0 at the start, |W_ext| <= 408) then reported "energy was created".
TEST(InspectSession, SetOfAStiffnessDoesNotLookLikeCreatedEnergy) {
  InspectSession s(test::scenepath("flying_spaghetti.toml"), {}, nullptr);
  s.until(3.0);
  s.set("solver.dt", "1e-4");
  s.set("beam.spaghetti.EI", "20000");
  const RunResult r = s.step(100);
  EXPECT_FALSE(r.failed) << r.message;
  EXPECT_EQ(r.steps, 100);
  // Back across it too: the state from before the set is checked against the current model.
  s.back(150);
  const RunResult r2 = s.step(100);
  EXPECT_FALSE(r2.failed) << r2.message;
}

// The end cannot move before the state (a state past t_end is one `load` refuses).
TEST(InspectSession, SetCannotMoveTEndBeforeTheState) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  s.until(0.5);
  const State before = s.state();
  EXPECT_THROW(s.set("solver.t_end", "0.25"), CommandError);
  expectSameState(s.state(), before);
  EXPECT_EQ(s.model().solver.tEnd, 3.0);
  s.set("solver.t_end", "0.5");
  EXPECT_TRUE(s.simulator().finished(s.state()));
}

// `state` names a beam end's values as the history columns (and the scene's `fix`, the paper's
// symbols) do: BEAM.end.x, .y, .phi are "x ..., y ..., phi ..." on the row of beam BEAM.end.
TEST(InspectSession, StateNamesTheBeamEndsAsTheHistoryColumns) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  s.step(3);
  const std::string table = stateTable(s);
  const std::vector<std::string> columns = HistoryWriter::columns(s.model());
  for (const auto& beam : s.model().beams)
    for (const std::string end : {"start", "end"}) {
      const std::string prefix = beam.name + "." + end + ".";
      std::vector<std::string> names;
      for (const auto& c : columns)
        if (c.rfind(prefix, 0) == 0) names.push_back(c.substr(prefix.size()));
      ASSERT_EQ(names.size(), 3u) << prefix;
      const auto at = table.find("beam " + beam.name + "." + end + " ");
      ASSERT_NE(at, std::string::npos) << table;
      const std::string row = table.substr(at, table.find('\n', at) - at);
      std::size_t from = 0;
      for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string name = (i == 0 ? " " : ", ") + names[i] + " ";
        from = row.find(name, from);
        EXPECT_NE(from, std::string::npos) << "no '" << name << "' in order in: " << row;
      }
    }
}

// A `set` of the stop's stiffness while it is engaged: its sub-steps follow the new frequency
// (at k x 1000 the old one's sub-steps would be omega h = 4.7, beyond RK4's 2.83, and the run
// would blow up), and the contact ends with the new spring's shorter half period.
TEST(InspectSession, ASetOfTheStiffnessWhileEngagedResizesTheSubSteps) {
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  ASSERT_FALSE(s.untilContact().failed);
  s.set("joint.B.end_stop.stiffness", "1e12");
  const RunResult out = s.untilRelease();
  ASSERT_FALSE(out.failed) << out.message;
  const Contact& c = s.simulator().contacts().at(0);
  const double pi = std::acos(-1.0);
  EXPECT_GT(c.omega, 1e6) << "the frequency taken again at k = 1e12";
  EXPECT_NEAR((c.tEnd - c.tStart) * c.omega / pi, 1.0, 1e-2);
}

}  // namespace
}  // namespace efgsim

namespace efgsim {
namespace {

const std::vector<std::string> kAlpha = {"solver.integrator=generalized_alpha"};

// Generalized-alpha carries an algorithmic acceleration from step to step (and its Newton
// counts): a checkpoint with an engaged stop loads into a fresh session and continues bit for
// bit as the uninterrupted run. `until contact` works from the steps' contact records (the
// state is at the end of the step in which the stop engaged). (Modified Newton's factor is not
// in the checkpoint, see below; on this scene it is refreshed at nearly every step's first
// iteration, 59 of the 60 here, as h = t1 - t differs from the last factor's in its last bits.)
TEST(InspectSession, AGeneralizedAlphaCheckpointLoadsAndContinuesBitForBit) {
  InspectSession s(test::scenepath("translational_joint.toml"), kAlpha, nullptr);
  ASSERT_EQ(s.simulator().integratorName(), "generalized-alpha");
  const RunResult r = s.untilContact();
  ASSERT_FALSE(r.failed) << r.message;
  EXPECT_FALSE(r.atEvent);
  EXPECT_NE(r.message.find("inside the step"), std::string::npos) << r.message;
  ASSERT_EQ(s.simulator().contacts().size(), 1u);
  EXPECT_GT(s.simulator().newtonCounts().steps, 0);
  const std::string file = tempFile("alpha.json");
  s.save(file);
  const State saved = s.state();
  const NewtonCounts atSave = s.simulator().newtonCounts();
  s.step(60);  // through the engagement (about 21 ms) and beyond
  const State later = s.state();
  const std::vector<Contact> contacts = s.simulator().contacts();

  InspectSession fresh(test::scenepath("translational_joint.toml"), kAlpha, nullptr);
  fresh.load(file);
  expectSameState(fresh.state(), saved);
  EXPECT_EQ(fresh.simulator().newtonCounts().iterations, atSave.iterations);
  fresh.step(60);
  expectSameState(fresh.state(), later);
  expectSameContacts(fresh.simulator().contacts(), contacts);
  EXPECT_EQ(fresh.simulator().newtonCounts().steps, s.simulator().newtonCounts().steps);
  fs::remove(file);
}

// Generalized-alpha locates no deepest point inside its steps: until peak is refused, naming it.
TEST(InspectSession, UntilPeakIsRefusedForGeneralizedAlpha) {
  InspectSession s(test::scenepath("translational_joint.toml"), kAlpha, nullptr);
  try {
    s.untilPeak();
    ADD_FAILURE() << "until peak ran";
  } catch (const CommandError& e) {
    EXPECT_NE(std::string(e.what()).find("generalized-alpha (solver.integrator = "
                                         "\"generalized_alpha\") locates no deepest points"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(s.state().step, 0);
}

}  // namespace
}  // namespace efgsim

namespace efgsim {
namespace {

// Away from contacts too (the flying spaghetti under its load ramp): a checkpoint loads and
// continues bit for bit, and `back` replays the same steps.
void expectAlphaContinuesAfterLoadAndBack(const std::string& newton) {
  const std::vector<std::string> sets = {"solver.integrator=generalized_alpha", "solver.t_end=1",
                                         "solver.newton=" + newton};
  InspectSession s(test::scenepath("flying_spaghetti.toml"), sets, nullptr);
  s.step(17);
  const State saved = s.state();
  const std::string file = tempFile("alpha-free-" + newton + ".json");
  s.save(file);
  s.step(40);
  const State later = s.state();
  InspectSession fresh(test::scenepath("flying_spaghetti.toml"), sets, nullptr);
  fresh.load(file);
  fresh.step(40);
  expectSameState(fresh.state(), later);
  EXPECT_EQ(s.back(40), 40);
  expectSameState(s.state(), saved);
  s.step(40);
  expectSameState(s.state(), later);
  fs::remove(file);
}

TEST(InspectSession, AFullNewtonAlphaRunContinuesBitForBitAfterLoadAndBack) {
  expectAlphaContinuesAfterLoadAndBack("full");
}

// Modified Newton keeps its LU factor of M + beta' h^2 K across steps inside GeneralizedAlpha,
// and neither SimulatorMemo nor a checkpoint carries it: after a load (no factor) or a back (the
// factor of a later step) the first step solves with another matrix and its converged q differs
// in the last bits. Enabled once the engine restores the factor (reported to the engine owner).
TEST(InspectSession, AModifiedNewtonAlphaRunContinuesBitForBitAfterLoadAndBack) {
  expectAlphaContinuesAfterLoadAndBack("modified");
}

}  // namespace
}  // namespace efgsim
