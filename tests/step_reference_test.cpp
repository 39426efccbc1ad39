// The histories of the paper's scenes (and of the mechanisms and integrators beside them) agree
// with those recorded before the explicit step was made faster (issue 20), to 1e-12 relative:
// a faster step may change the order of floating-point operations, never the results beyond
// round-off. The references in tests/data/step_reference/ were written by this test with
//   EFGSIM_WRITE_STEP_REFERENCE=1 ./build/tests/efgsim_tests --gtest_filter='StepReference.*'
// at commit 7b86bca (before issue 20's changes); they are not to be rewritten to make a change
// pass. Each file: per record one line "t q_0 .. q_n-1 qdot_0 .. qdot_n-1" (%.17g).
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
  double tEnd;  // [time]
  int every;    // a record every this many steps, and at the end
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
    if (s.step % c.every == 0 || sim.finished(s)) record();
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

// Largest |x| over [b, e) of a record: the scale a 1e-12 relative difference is measured on.
double scaleOf(const std::vector<double>& r, std::size_t b, std::size_t e) {
  double m = 0.0;
  for (std::size_t k = b; k < e; ++k) m = std::max(m, std::abs(r[k]));
  return m;
}

// t, q and qdot of every record within 1e-12 of the reference's largest |t|, |q_i|, |qdot_i|.
void expectSameHistory(const Case& c) {
  const auto now = history(c);
  if (std::getenv("EFGSIM_WRITE_STEP_REFERENCE")) {
    writeReference(referencePath(c), now);
    GTEST_SKIP() << "wrote " << referencePath(c);
  }
  const auto ref = readReference(referencePath(c));
  ASSERT_GE(ref.size(), 3u) << referencePath(c);
  ASSERT_EQ(now.size(), ref.size()) << c.name;
  const std::size_t n = (ref[0].size() - 1) / 2;
  double worst = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    ASSERT_EQ(now[i].size(), ref[i].size()) << c.name << " record " << i;
    EXPECT_NEAR(now[i][0], ref[i][0], 1e-12 * std::abs(ref[i][0])) << c.name << " record " << i;
    const double sq = scaleOf(ref[i], 1, 1 + n), sv = scaleOf(ref[i], 1 + n, 1 + 2 * n);
    for (std::size_t k = 1; k < ref[i].size(); ++k) {
      const double diff = std::abs(now[i][k] - ref[i][k]);
      const double rel = diff == 0.0 ? 0.0 : diff / (k <= n ? sq : sv);  // 0 scale: exact
      worst = std::max(worst, rel);
      ASSERT_LE(rel, 1e-12) << c.name << " record " << i << " (t = " << ref[i][0] << ") "
                            << (k <= n ? "q_" : "qdot_") << (k - 1) % n;
    }
  }
  std::printf("%s: %zu records, largest difference %.3g relative\n", c.name, ref.size(), worst);
}

}  // namespace

TEST(StepReference, SpaghettiEfgRk4AgreesWithTheRecordedHistory) {
  expectSameHistory({"spaghetti_efg_rk4", "flying_spaghetti.toml", {}, 10.0, 500});
}

TEST(StepReference, SpaghettiFemRk4AgreesWithTheRecordedHistory) {
  expectSameHistory({"spaghetti_fem_rk4",
                     "flying_spaghetti.toml",
                     {"beam.spaghetti.discretization.method=fem"},
                     10.0,
                     500});
}

TEST(StepReference, SpaghettiDormandPrinceAgreesWithTheRecordedHistory) {
  expectSameHistory(
      {"spaghetti_dopri5", "flying_spaghetti.toml", {"solver.integrator=dopri5"}, 10.0, 400});
}

// The paper's whole run (t = 0 .. 3: the contacts of B with the stop from t = 1.35 on), each way
// of integrating the engaged stop, and with the constant mass matrix.
TEST(StepReference, JointAgreesWithTheRecordedHistory) {
  expectSameHistory({"joint_rk4", "translational_joint.toml", {}, 3.0, 100});
}

TEST(StepReference, JointImpulseSplitAgreesWithTheRecordedHistory) {
  expectSameHistory({"joint_impulse",
                     "translational_joint.toml",
                     {"solver.end_stop_integration=impulse"},
                     3.0,
                     100});
}

TEST(StepReference, JointConstantMassAgreesWithTheRecordedHistory) {
  expectSameHistory({"joint_constant_mass",
                     "translational_joint.toml",
                     {"solver.joint_mass=constant"},
                     3.0,
                     100});
}

TEST(StepReference, JointDormandPrinceAgreesWithTheRecordedHistory) {
  expectSameHistory(
      {"joint_dopri5", "translational_joint.toml", {"solver.integrator=dopri5"}, 3.0, 200});
}

TEST(StepReference, SliderCrankAgreesWithTheRecordedHistory) {
  expectSameHistory({"slider_crank", "slider_crank.toml", {}, 1.0, 250});
}
