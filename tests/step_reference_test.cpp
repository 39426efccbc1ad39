// The histories of the paper's scenes (and of the mechanisms and integrators beside them) agree
// with those recorded before the explicit step was made faster (issue 20): a faster step may
// change the order of floating-point operations, never the results beyond round-off. The
// references in tests/data/step_reference/ were written by this test with
//   EFGSIM_WRITE_STEP_REFERENCE=1 ./build/tests/efgsim_tests --gtest_filter='StepReference.*'
// at commit 7b86bca (before issue 20's changes); they are not to be rewritten to make a change
// pass. Each file: per record one line "t q_0 .. q_n-1 qdot_0 .. qdot_n-1" (%.17g).
//
// q and qdot are compared relative to the largest |q_i| and |qdot_i| of the whole reference
// history: 1e-12 up to `exactUntil`, where round-off alone stays below that. How fast round-off
// grows past it was measured by reordering one sum (the mass solve's backward sweep, issue 20):
// after the spaghetti's load pulse qdot drifts to 4e-12 by t = 10; each contact of the joint's
// end stop turns it into differences of the order of the event location's tolerance, which the
// stiff stop amplifies (up to 1.4e-5 of the largest |qdot| by t = 3, with the constant mass
// matrix); and the adaptive Dormand-Prince controller can turn it into different step sizes,
// so that its runs agree to the order of its tolerance (rtol 1e-6), compared at the end time,
// where both land. Beyond `exactUntil` a case allows `later`: 1e-10 after the spaghetti's load,
// 1e-9 for the slider-crank (measured 5e-12 and 1e-11), 1e-6 for Dormand-Prince, and for the
// joint after its contacts 1e-3, a check that the solution is the same one (a change of the
// physics shows in percents), no longer a measure of round-off.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/simulator.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

struct Case {
  const char* name;   // reference file name (without .txt)
  const char* scene;  // scenes/<scene>
  std::vector<std::string> sets;
  double tEnd;        // [time]
  int every;          // a record every this many steps, and at the end (0: at the end only)
  double exactUntil;  // [time] 1e-12 relative up to here
  double later;       // the relative difference allowed after exactUntil
};

std::string referencePath(const Case& c) {
  return std::string(EFGSIM_SOURCE_DIR) + "/tests/data/step_reference/" + c.name + ".txt";
}

// One record per `every` steps: t, q, qdot.
std::vector<std::vector<double>> history(const Case& c) {
  const Model model = buildModel(loadScene(test::scenepath(c.scene), c.sets));
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(model));
  SolverSpec spec = model.solver;
  spec.tEnd = c.tEnd;
  Simulator sim(dynamics, spec);
  State s = dynamics->initialState();
  std::vector<std::vector<double>> records;
  auto record = [&] {
    std::vector<double> r{s.t};
    r.insert(r.end(), s.q.data(), s.q.data() + s.q.size());
    r.insert(r.end(), s.qdot.data(), s.qdot.data() + s.qdot.size());
    records.push_back(std::move(r));
  };
  record();
  while (!sim.finished(s)) {
    if (!sim.advance(s)) {
      ADD_FAILURE() << c.name << ": " << sim.failure().message;
      return records;
    }
    if ((c.every > 0 && s.step % c.every == 0) || sim.finished(s)) record();
  }
  return records;
}

std::vector<std::vector<double>> readReference(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> records;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<double> r;
    for (std::string f; fields >> f;) r.push_back(std::strtod(f.c_str(), nullptr));
    records.push_back(std::move(r));
  }
  return records;
}

void writeReference(const std::string& path, const std::vector<std::vector<double>>& records) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr) << path;
  for (const auto& r : records) {
    for (std::size_t k = 0; k < r.size(); ++k) std::fprintf(f, k ? " %.17g" : "%.17g", r[k]);
    std::fputc('\n', f);
  }
  ASSERT_EQ(std::fclose(f), 0) << path;
}

// Largest |x| over entries [b, e) of all records: the scale differences are measured on.
double scaleOf(const std::vector<std::vector<double>>& records, std::size_t b, std::size_t e) {
  double m = 0.0;
  for (const auto& r : records)
    for (std::size_t k = b; k < e && k < r.size(); ++k) m = std::max(m, std::abs(r[k]));
  return m;
}

void expectSameHistory(const Case& c) {
  const auto now = history(c);
  if (std::getenv("EFGSIM_WRITE_STEP_REFERENCE")) {
    writeReference(referencePath(c), now);
    GTEST_SKIP() << "wrote " << referencePath(c);
  }
  const auto ref = readReference(referencePath(c));
  ASSERT_GE(ref.size(), 2u) << referencePath(c);
  ASSERT_EQ(now.size(), ref.size()) << c.name;
  const std::size_t n = (ref[0].size() - 1) / 2;
  const double sq = scaleOf(ref, 1, 1 + n), sv = scaleOf(ref, 1 + n, 1 + 2 * n);
  double worstExact = 0.0, worstLater = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    ASSERT_EQ(now[i].size(), ref[i].size()) << c.name << " record " << i;
    const bool exact = ref[i][0] <= c.exactUntil;
    const double tol = exact ? 1e-12 : c.later;
    EXPECT_NEAR(now[i][0], ref[i][0], tol * std::abs(ref[i][0])) << c.name << " record " << i;
    for (std::size_t k = 1; k < ref[i].size(); ++k) {
      const double diff = std::abs(now[i][k] - ref[i][k]);
      const double rel = diff == 0.0 ? 0.0 : diff / (k <= n ? sq : sv);  // 0 scale: exact
      (exact ? worstExact : worstLater) = std::max(exact ? worstExact : worstLater, rel);
      ASSERT_LE(rel, tol) << c.name << " record " << i << " (t = " << ref[i][0] << ") "
                          << (k <= n ? "q_" : "qdot_") << (k - 1) % n;
    }
  }
  std::printf("%s: %zu records, largest difference %.3g relative to t = %g, %.3g after\n", c.name,
              ref.size(), worstExact, c.exactUntil, worstLater);
}

}  // namespace

TEST(StepReference, SpaghettiEfgRk4AgreesWithTheRecordedHistory) {
  expectSameHistory({"spaghetti_efg_rk4", "flying_spaghetti.toml", {}, 10.0, 250, 3.0, 1e-10});
}

TEST(StepReference, SpaghettiFemRk4AgreesWithTheRecordedHistory) {
  expectSameHistory({"spaghetti_fem_rk4",
                     "flying_spaghetti.toml",
                     {"beam.spaghetti.discretization.method=fem"},
                     10.0,
                     250,
                     3.0,
                     1e-10});
}

TEST(StepReference, SpaghettiDormandPrinceAgreesWithTheRecordedHistory) {
  expectSameHistory({"spaghetti_dopri5",
                     "flying_spaghetti.toml",
                     {"solver.integrator=dopri5"},
                     10.0,
                     0,
                     0.0,
                     1e-6});
}

// The paper's whole run (t = 0 .. 3: the contacts of B with the stop from t = 1.35 on), each way
// of integrating the engaged stop, and with the constant mass matrix.
TEST(StepReference, JointAgreesWithTheRecordedHistory) {
  expectSameHistory({"joint_rk4", "translational_joint.toml", {}, 3.0, 50, 1.3, 1e-3});
}

TEST(StepReference, JointImpulseSplitAgreesWithTheRecordedHistory) {
  expectSameHistory({"joint_impulse",
                     "translational_joint.toml",
                     {"solver.end_stop_integration=impulse"},
                     3.0,
                     50,
                     1.3,
                     1e-3});
}

TEST(StepReference, JointConstantMassAgreesWithTheRecordedHistory) {
  expectSameHistory({"joint_constant_mass",
                     "translational_joint.toml",
                     {"solver.joint_mass=constant"},
                     3.0,
                     50,
                     1.3,
                     1e-3});
}

// Before the first contact only: across it two runs of Dormand-Prince that differ by round-off
// differ by percents (measured: 4e-2 in q at t = 1.96), the controller's steps through the stop
// being different ones.
TEST(StepReference, JointDormandPrinceAgreesWithTheRecordedHistory) {
  expectSameHistory({"joint_dopri5",
                     "translational_joint.toml",
                     {"solver.integrator=dopri5"},
                     1.3,
                     0,
                     0.0,
                     1e-6});
}

TEST(StepReference, SliderCrankAgreesWithTheRecordedHistory) {
  expectSameHistory({"slider_crank", "slider_crank.toml", {}, 3.0, 250, 1.0, 1e-9});
}

// Dormand-Prince's first-same-as-last reuse changes nothing but the count of evaluations: the
// same steps bit for bit as evaluating every stage, one evaluation a step fewer, except where
// a step starts on a breakpoint of a load (the spaghetti's pulse ends at t = 2.5: a stage
// taken from the left of a jump is not the one from its right) and after a restore.
TEST(StepReference, DormandPrinceReusesItsLastStageWithoutChangingAStep) {
  const Model model = buildModel(loadScene(test::scenepath("flying_spaghetti.toml"), {}));
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(model));
  RungeKutta reusing(dormandPrince54(), dynamics), plain(dormandPrince54(), dynamics);
  ASSERT_TRUE(reusing.reusesLastStage());
  plain.reuseLastStage(false);
  State a = dynamics->initialState(), b = a;
  a.t = b.t = 2.4;
  auto stepBoth = [&](double h) {
    reusing.step(a, h);
    plain.step(b, h);
    ASSERT_EQ(a.t, b.t);
    ASSERT_TRUE(a.q == b.q && a.qdot == b.qdot && a.work == b.work) << "t = " << a.t;
  };
  for (int k = 0; k < 50; ++k) stepBoth(1e-3);
  EXPECT_EQ(plain.rhsEvaluations(), 7 * 50);
  EXPECT_EQ(reusing.rhsEvaluations(), 7 + 6 * 49);
  stepBoth(2.5 - a.t);  // lands on the jump
  stepBoth(1e-3);       // starts on it: all seven stages
  stepBoth(1e-3);
  EXPECT_EQ(reusing.rhsEvaluations(), 7 + 6 * 49 + 6 + 7 + 6);
  // A rejected step is undone: the next one starts where the last stage was not taken.
  const long before = reusing.rhsEvaluations();
  reusing.step(a, 1e-3);
  reusing.restore(a);
  plain.step(b, 1e-3);
  plain.restore(b);
  stepBoth(5e-4);
  EXPECT_EQ(reusing.rhsEvaluations(), before + 6 + 7);
}
