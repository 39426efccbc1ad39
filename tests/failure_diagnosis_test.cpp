// A failed run names its likely cause (issue 18): a step beyond the stability limit gets a
// smaller step suggested (tests/cli_test.cpp, tests/dynamics_test.cpp); a blow-up with the step
// well inside the limit blames the loads or the model, naming the load that pulls hardest for
// its beam's stiffness, and suggests no step. The load measure, a cantilever's end rotation in
// linear statics (engine/load_scale.hpp), is checked against the static solver.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "engine/load_scale.hpp"
#include "engine/simulator.hpp"
#include "engine/static_solver.hpp"
#include "tests/child_process.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

// A cantilever clamped at x = 0 (L = 2, EI = 3, FEM, 161 nodes), linear statics, with `load`
// (a [[load]] table's body) on it.
Model cantilever(const std::string& load) {
  const std::string text = R"(
[solver]
kind = "static"
linear = true
[[beam]]
name = "arm"
start = [0.0, 0.0]
end = [2.0, 0.0]
EA = 1e5
GA = 4e4
EI = 3.0
[beam.discretization]
method = "fem"
nodes = 161
[[support]]
beam = "arm"
at = "start"
fix = ["u", "v", "phi"]
[[load]]
name = "pull"
beam = "arm"
)" + load;
  return buildModel(parseScene(text, "cantilever.toml"));
}

// Runs a dynamic scene until it fails; false in *failed if it ran to its end.
StepFailure runUntilFailure(const char* scene, const std::vector<std::string>& sets, bool* failed) {
  const Model m = buildModel(loadScene(test::scenepath(scene), sets));
  const auto dyn = std::make_shared<const Dynamics>(Dynamics::build(m));
  Simulator sim(dyn, m.solver);
  State s = dyn->initialState();
  bool ok = true;
  while (ok && !sim.finished(s)) ok = sim.advance(s);
  *failed = !ok;
  return sim.failure();
}

}  // namespace

// For each kind of load the measure equals the end rotation the static solver computes (FEM
// at 161 nodes: exact for point loads, h^2 for distributed ones), and its value and component
// are the load's part across the beam (the clamp is at x = 0, so a point load is placed in the
// half farther from it, where the measure puts its clamp too).
TEST(LoadScale, IsTheCantileverEndRotationOfTheStaticSolver) {
  struct Case {
    const char* load;
    const char* component;
    double value;
  } cases[] = {
      {"at = \"end\"\nforce = [0.0, -0.03]\n", "transverse force", 0.03},
      // At x = 1.5 with a pull along the axis, which bends nothing: a = 1.5 from the clamp.
      {"at = 1.5\nforce = [0.5, -0.03]\n", "transverse force", 0.03},
      {"at = \"end\"\nmoment = 0.02\n", "moment", 0.02},
      {"kind = \"distributed\"\nq = [0.2, 0.01]\n", "transverse distributed force", 0.01},
      {"kind = \"distributed\"\nm = -0.004\n", "distributed moment", 0.004},
  };

  for (const Case& c : cases) {
    const Model m = cantilever(c.load);
    const StaticResult r = solveStatic(m);
    ASSERT_TRUE(r.converged) << r.message;
    const double tipRotation = std::abs(fieldAt(m.beams[0], r.d, m.beams[0].length)[2]);
    const auto l = largestLoad(m, 0.0);
    ASSERT_TRUE(l.has_value()) << c.load;
    EXPECT_STREQ(l->component, c.component);
    EXPECT_DOUBLE_EQ(l->value, c.value) << c.load;
    EXPECT_EQ(l->beam, "arm");
    EXPECT_NEAR(l->rotation, tipRotation, 1e-4 * tipRotation) << c.load;
  }
}

// The load's time history scales it, and a load that does not act is not named.
TEST(LoadScale, FollowsTheLoadHistory) {
  const Model m = cantilever(
      "at = \"end\"\nmoment = 0.5\nhistory = { kind = \"pulse\", start = 1.0, end = 2.0 }\n");
  EXPECT_FALSE(largestLoad(m, 0.5).has_value());
  const auto l = largestLoad(m, 1.5);
  ASSERT_TRUE(l.has_value());
  EXPECT_DOUBLE_EQ(l->rotation, 0.5 * 2.0 / 3.0);
}

// The joint scene with its torque raised to 1e12 blows up at the first step although its
// step is 0.14 of the stability limit, and would at any step (1e-5 too): the message says the
// step is not the likely cause, names the torque and its measure (M L / EI = 1e12 * 4 / 50),
// and suggests no step.
TEST(RunFailure, BlowUpWithTheStepWellInsideItsLimitBlamesTheLoads) {
  for (const char* dt : {"solver.dt=1e-3", "solver.dt=1e-5"}) {
    bool failed = false;
    const StepFailure f = runUntilFailure(
        "translational_joint.toml", {"load.torque.moment=1e12", dt, "solver.t_end=0.01"}, &failed);
    ASSERT_TRUE(failed) << dt;
    const std::string& msg = f.message;
    EXPECT_TRUE(std::isnan(f.suggestedDt)) << msg;
    EXPECT_EQ(msg.find("try solver.dt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("so the step is not the likely cause: the loads or the model are out of "
                       "range"),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("(moment 1e+12 at t = "), std::string::npos) << msg;
    EXPECT_NE(msg.find("by 8e+10 rad in linear statics"), std::string::npos) << msg;
    EXPECT_NE(msg.find("the energy put in by t = "), std::string::npos) << msg;
  }
}

// A step beyond the limit still gets a smaller step suggested: the diagnosis above is only for
// a step well inside the limit (the flying spaghetti at dt = 0.05, 7 times its limit).
TEST(RunFailure, StepBeyondTheLimitStillGetsASmallerStepSuggested) {
  bool failed = false;
  const StepFailure f = runUntilFailure("flying_spaghetti.toml", {"solver.dt=0.05"}, &failed);
  ASSERT_TRUE(failed);
  EXPECT_NE(f.message.find("try solver.dt"), std::string::npos) << f.message;
  EXPECT_LT(f.suggestedDt, 0.05);
  EXPECT_EQ(f.message.find("not the likely cause"), std::string::npos) << f.message;
}
