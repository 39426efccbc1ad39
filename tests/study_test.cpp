// efgsim study's measuring parts (tools/study): steps that land exactly on output times, the
// observed order of RK4 through the metrics, the closed-form reference, and the errors a
// study gives for metrics that do not fit the scene.
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <set>

#include "engine/dynamics.hpp"
#include "engine/simulator.hpp"
#include "test_support.hpp"
#include "tools/scene/scene_loader.hpp"
#include "tools/study/case_run.hpp"
#include "tools/study/chart_names.hpp"
#include "tools/study/closed_form.hpp"
#include "tools/study/study_plan.hpp"

namespace efgsim {
namespace {

// True if f throws an InputError that is not a SceneError: an error of study's command line,
// study.json or a case result, not of a scene file (both are reported with exit status 2).
bool throwsInputErrorNotSceneError(const std::function<void()>& f) {
  try {
    f();
  } catch (const SceneError&) {
    return false;
  } catch (const InputError&) {
    return true;
  } catch (...) {
    return false;
  }
  return false;
}

TEST(Study, StepsLandExactlyOnOutputTimesAndBarelyChangeTheRun) {
  // dt = 3e-3 puts none of the times on a step; 2.5 is also the end of the load pulse.
  const Scene scene =
      loadScene(test::scenepath("flying_spaghetti.toml"), {"solver.dt=3e-3", "solver.t_end=4.5"});
  const Model model = buildModel(scene);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(model));
  const Dynamics& dyn = *dynamics;
  const std::vector<double> times{0.01, 1.0, 2.5, 4.0001};
  std::vector<int> visits(times.size(), 0);
  std::vector<double> seen(times.size(), NAN);
  Simulator landing(dynamics, model.solver), plain(dynamics, model.solver);
  landing.setLandingTimes(times, [&](std::size_t k, const State& s) {
    ++visits[k];
    seen[k] = s.t;
  });
  State a = dyn.initialState(), b = dyn.initialState();
  while (!landing.finished(a)) ASSERT_TRUE(landing.advance(a));
  while (!plain.finished(b)) ASSERT_TRUE(plain.advance(b));
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_EQ(visits[k], 1) << times[k];
    EXPECT_EQ(seen[k], times[k]);
  }
  EXPECT_EQ(a.step, b.step);  // the step count is the run's, splits are inside steps
  // A split step is as accurate as a whole one: the landings change the run by less than the
  // run's own RK4 error (against dt = 2.5e-4).
  const Scene fine =
      loadScene(test::scenepath("flying_spaghetti.toml"), {"solver.dt=2.5e-4", "solver.t_end=4.5"});
  const Model fineModel = buildModel(fine);
  const auto fineDynamics = std::make_shared<const Dynamics>(Dynamics::build(fineModel));
  const Dynamics& fineDyn = *fineDynamics;
  Simulator ref(fineDynamics, fineModel.solver);
  State c = fineDyn.initialState();
  while (!ref.finished(c)) ASSERT_TRUE(ref.advance(c));
  const double change = (a.q - b.q).cwiseAbs().maxCoeff(), own = (b.q - c.q).cwiseAbs().maxCoeff();
  EXPECT_LT(change, 0.5 * own) << change << " vs the RK4 error " << own;
  EXPECT_GT(change, 0.0) << "the landing times changed nothing";
}

double valueAt(const std::string& dt, const std::string& metric) {
  const Scene scene =
      loadScene(test::scenepath("flying_spaghetti.toml"), {"solver.dt=" + dt, "solver.t_end=3"});
  const CaseResult r = runCase(scene, {Metric::parse(metric)});
  EXPECT_TRUE(r.ok) << r.message;
  return r.values.at(0).at(0);
}

TEST(Study, Rk4ConvergesAtFourthOrderInAStudyMetric) {
  // The tip after the pulse, at dt small enough that every mode is resolved (at dt >= 2e-3
  // the highest modes are still pre-asymptotic; docs/results/accuracy-vs-speed.md).
  const std::string m = "spaghetti.end.x@2.9";
  const double ref = valueAt("1.25e-4", m);
  const double e1 = std::abs(valueAt("1e-3", m) - ref), e2 = std::abs(valueAt("5e-4", m) - ref);
  const double order = std::log2(e1 / e2);
  EXPECT_GT(order, 3.5) << e1 << " " << e2;
  EXPECT_LT(order, 4.6) << e1 << " " << e2;
}

TEST(Study, TheCantileverClosedFormIsMetByFemAtTheNodes) {
  // FEM with reduced integration is nodally exact for the Timoshenko cantilever; the scene's
  // [reference] value must be that closed form.
  const Scene scene =
      loadScene(test::scenepath("cantilever.toml"), {"beam.cantilever.discretization.method=fem"});
  const ClosedForm closed = closedFormOf(scene, loadScene(test::scenepath("cantilever.toml")));
  ASSERT_TRUE(closed.applies()) << closed.why;
  const CaseResult r =
      runCase(scene, {Metric::parse("cantilever.end.v"), Metric::parse("cantilever.end.phi")});
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.values[0][0], closed.values.at("cantilever.end.v"), 1e-9);
  // The rotation is not nodally exact: it converges to the scene's closed form at second
  // order (the error falls 4x from 11 to 21 nodes), from below 1 % at 11 nodes.
  const double phi = closed.values.at("cantilever.end.phi");
  const Scene finer = loadScene(
      test::scenepath("cantilever.toml"),
      {"beam.cantilever.discretization.method=fem", "beam.cantilever.discretization.nodes=21"});
  const CaseResult f = runCase(finer, {Metric::parse("cantilever.end.phi")});
  ASSERT_TRUE(f.ok);
  const double e11 = std::abs(r.values[1][0] - phi), e21 = std::abs(f.values[0][0] - phi);
  EXPECT_LT(e11, 0.01 * std::abs(phi));
  EXPECT_NEAR(e11 / e21, 4.0, 0.2) << e11 << " " << e21;
}

TEST(Study, MetricsThatDoNotFitTheSceneAreInputErrors) {
  for (const char* bad : {"x@", "x@-1", "contact0", "rms:"})
    EXPECT_TRUE(throwsInputErrorNotSceneError([&] { Metric::parse(bad); })) << bad;
  const Scene fs = loadScene(test::scenepath("flying_spaghetti.toml"), {"solver.t_end=0.1"});
  for (const char* bad : {"spaghetti.tip.x@0.05",  // no column
                          "spaghetti.end.x@0.5",   // after t_end
                          "contact1",              // no joint
                          "spaghetti.end.v"})      // static metric
    EXPECT_TRUE(throwsInputErrorNotSceneError([&] { runCase(fs, {Metric::parse(bad)}); })) << bad;
  const Scene cantilever = loadScene(test::scenepath("cantilever.toml"));
  EXPECT_TRUE(throwsInputErrorNotSceneError([&] { runCase(cantilever, {Metric::parse("x@1")}); }));
  // A case whose scene does not build is the scene's error.
  const Scene bad = loadScene(test::scenepath("cantilever.toml"), {"beam.cantilever.EI=-1"});
  EXPECT_THROW(runCase(bad, {Metric::parse("cantilever.end.v")}), SceneError);
}

TEST(Study, ThePlanIsTheCrossProductWithTheLastVaryFastest) {
  StudyPlan p;
  p.sets = {"solver.t_end=1"};
  p.vary = {StudyPlan::parseVary("a=1,2"), StudyPlan::parseVary("b=x,y,z")};
  ASSERT_EQ(p.caseCount(), 6);
  EXPECT_EQ(p.caseValues(0), (std::vector<std::string>{"1", "x"}));
  EXPECT_EQ(p.caseValues(4), (std::vector<std::string>{"2", "y"}));
  EXPECT_EQ(p.caseSets(5), (std::vector<std::string>{"solver.t_end=1", "a=2", "b=z"}));
  EXPECT_TRUE(throwsInputErrorNotSceneError([] { StudyPlan::parseVary("a="); }));
  EXPECT_TRUE(throwsInputErrorNotSceneError([] { StudyPlan::parseVary("a=1,,2"); }));
  const StudyPlan q = StudyPlan::fromJson(p.toJson());
  EXPECT_EQ(q.caseSets(3), p.caseSets(3));
}

TEST(Study, AVaryThatIsNotAListOfDistinctValuesIsAnInputErrorNamingIt) {
  for (const char* bad :
       {"", "=", "=1,2", "a", "a=", "a=,", "a=1,", "a=,1", "a=1,,2", "a b=1", "a..b=1", ".a=1",
        "a.=1", "a=11,11", "a=11,11.0", "a=1e-3,0.001", "a=x,y,x"}) {
    try {
      StudyPlan::parseVary(bad);
      ADD_FAILURE() << "accepted --vary " << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.location, std::string("--vary ") + bad);
      EXPECT_EQ(dynamic_cast<const SceneError*>(&e), nullptr) << "a --vary is not a scene file";
    }
  }
  EXPECT_EQ(StudyPlan::parseVary("a.b=1,x,2.5h").values,
            (std::vector<std::string>{"1", "x", "2.5h"}));
}

TEST(Study, APlanVariesEachSettingOnceAndMeasuresEachMetricOnce) {
  StudyPlan p;
  p.metrics = {"x@1"};
  p.vary = {StudyPlan::parseVary("a=11,21"), StudyPlan::parseVary("b=1")};
  EXPECT_NO_THROW(p.check());
  p.vary.push_back(StudyPlan::parseVary("a=31"));  // the second would silently win in every case
  try {
    p.check();
    ADD_FAILURE() << "two --vary of a";
  } catch (const InputError& e) {
    EXPECT_EQ(dynamic_cast<const SceneError*>(&e), nullptr) << "a --vary is not a scene file";
    EXPECT_NE(std::string(e.what()).find("--vary a=31"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--vary a=11,21"), std::string::npos) << e.what();
  }
  p.vary.pop_back();
  p.metrics.push_back("x@1");
  EXPECT_TRUE(throwsInputErrorNotSceneError([&] { p.check(); }));
  // A study.json edited by hand is checked as the command line is.
  p.metrics.pop_back();
  nlohmann::json j = p.toJson();
  j["vary"][0]["values"] = {"11", "11"};
  EXPECT_TRUE(throwsInputErrorNotSceneError([&] { StudyPlan::fromJson(j); }));
}

// --reference closed where the scene has no closed form: an error of the command line, not
// of a scene file.
TEST(Study, ARefusedClosedReferenceIsAnInputError) {
  ClosedReference c;
  c.why = "no [reference] in the scene";
  EXPECT_EQ(
      std::string(closedRefused(c).what()),
      "--reference closed: the scene's closed form does not apply: no [reference] in the scene");
  EXPECT_TRUE(throwsInputErrorNotSceneError([&] { throw closedRefused(c); }));
}

TEST(Study, DistinctChartsNeverShareAFileName) {
  // Texts that look alike once reduced to file-name characters, and a very long one.
  const std::vector<std::string> metrics{"x@1e-1",
                                         "x@1e+1",
                                         "x@1e_1",
                                         "x_1e_1",
                                         "x@1e:1",
                                         "x@1e/1",
                                         std::string(1000, 'm') + "@1",
                                         std::string(1000, 'm') + "@2"};
  const std::vector<std::string> paths{"solver.dt", "solver_dt", "solver/dt", "a"};
  std::set<std::string> names;
  std::size_t charts = 0;
  for (std::size_t m = 0; m < metrics.size(); ++m) {
    names.insert(paretoChartName(m, metrics[m]));
    ++charts;
    for (std::size_t d = 0; d < paths.size(); ++d) {
      names.insert(convergenceChartName(m, metrics[m], d, paths[d]));
      ++charts;
    }
  }
  EXPECT_EQ(names.size(), charts);
  for (const auto& n : names) {
    EXPECT_LT(n.size(), 255u) << n;  // a file name, not a path
    EXPECT_EQ(n.find('/'), std::string::npos) << n;
    EXPECT_EQ(n.substr(n.size() - 4), ".png") << n;
  }
}
}  // namespace
}  // namespace efgsim

namespace efgsim {
namespace {

TEST(Study, AStopEnteredBetweenStagesOfAPlainStepIsResolved) {
  // Regression: at dt = 2e-3 with the landing times of an rms metric, the slider sat still
  // 0.24 mm from the stop's gap at t = 1.432 and accelerated into it within one step. The
  // step's end state was not engaged, so the plain RK4 step through the 1e9 spring was kept
  // and the run blew up (NaN at t = 1.492). The simulator now redoes any step in whose stages
  // a stop pushed.
  const Scene scene = loadScene(test::scenepath("translational_joint.toml"),
                                {"solver.dt=2e-3", "solver.t_end=1.5"});
  const CaseResult r = runCase(scene, {Metric::parse("rms:B.xi")});
  ASSERT_TRUE(r.ok) << r.message;
  // xi stays on the rail: s = x_B^N + xi within [-gap, L_N + gap] (x_B^N = 4, L_N = 20).
  for (double xi : r.values[0]) {
    EXPECT_GT(xi, -4.0 - 2e-3);
    EXPECT_LT(xi, 16.0 + 2e-3);
  }
}

}  // namespace
}  // namespace efgsim

namespace efgsim {
namespace {

// fuzz/study_seeds/regressions/case_json_count_1e300.txt: "rhs_evaluations": 50001e300 in a
// case.json was converted to a long by nlohmann's get<long>() (undefined behaviour, UBSan's
// float-cast-overflow). Every count is an integer in range, or the file is refused.
TEST(Study, ACaseJsonCountThatIsNotAnIntegerInRangeIsRefused) {
  const nlohmann::json good = {{"metrics", {"m"}},      {"t_end", 1.0},           {"ok", true},
                               {"message", ""},         {"values", {{1.0}}},      {"missing", {""}},
                               {"wall_build_s", 0.0},   {"wall_run_s", 0.0},      {"steps", 10},
                               {"rhs_evaluations", 40}, {"newton_iterations", 0}, {"unknowns", 6}};
  EXPECT_EQ(caseFromJson(good).rhsEvaluations, 40);
  for (const char* key : {"steps", "rhs_evaluations", "newton_iterations", "unknowns"})
    for (const nlohmann::json& bad :
         {nlohmann::json(50001e300), nlohmann::json(-1), nlohmann::json(1.5),
          nlohmann::json(18446744073709551615ull), nlohmann::json("7")}) {
      nlohmann::json j = good;
      j[key] = bad;
      EXPECT_THROW(caseFromJson(j), std::runtime_error) << key << " = " << bad.dump();
    }
  nlohmann::json j = good;
  j["unknowns"] = 2147483648L;  // beyond an int
  EXPECT_THROW(caseFromJson(j), std::runtime_error);
}

}  // namespace
}  // namespace efgsim

namespace efgsim {
namespace {

// fuzz/study_seeds/regressions/study_json_case_count_overflow.txt (found reading the code while
// writing the fuzz target): twenty --vary of ten values are 1e20 cases; caseCount() overflowed a
// long (undefined behaviour) and a wrapped count could pass the study's limit of 100000. The
// count is bounded in check(), so a study.json is refused as the command line is.
TEST(Study, APlanOfMoreThanTheMostCasesIsRefusedBeforeItsCountOverflows) {
  StudyPlan p;
  p.metrics = {"contact1"};
  const std::string ten = "1,2,3,4,5,6,7,8,9,10";
  for (int i = 0; i < 5; ++i) p.vary.push_back(StudyPlan::parseVary(fmt::format("p{}={}", i, ten)));
  ASSERT_EQ(kMaxStudyCases, 100000);
  EXPECT_NO_THROW(p.check());  // 10^5: the limit itself
  EXPECT_EQ(p.caseCount(), 100000);
  p.vary.push_back(StudyPlan::parseVary("q=1,2"));
  EXPECT_TRUE(throwsInputErrorNotSceneError([&] { p.check(); }));
  for (int i = 6; i < 20; ++i)
    p.vary.push_back(StudyPlan::parseVary(fmt::format("p{}={}", i, ten)));
  EXPECT_TRUE(throwsInputErrorNotSceneError([&] { p.check(); }));
  // The same in a study.json: the limit's plan with fifteen more lists added by hand.
  p.vary.resize(5);
  nlohmann::json j = p.toJson();
  for (int i = 5; i < 20; ++i)
    j["vary"].push_back({{"path", fmt::format("r{}", i)}, {"values", {"1", "2"}}});
  EXPECT_TRUE(throwsInputErrorNotSceneError([&] { StudyPlan::fromJson(j); }));
}

}  // namespace
}  // namespace efgsim
