// The closed-form reference of a study (tools/study/closed_form.hpp): computed from each case's
// own data, checked against values worked out by hand and against fine FEM runs, and refused
// (naming the setting) where its assumptions do not hold.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_support.hpp"
#include "tools/scene/scene_loader.hpp"
#include "tools/study/case_run.hpp"
#include "tools/study/closed_form.hpp"

namespace efgsim {
namespace {

ClosedForm cantileverWith(const std::vector<std::string>& sets) {
  const Scene file = loadScene(test::scenepath("cantilever.toml"));
  return closedFormOf(loadScene(test::scenepath("cantilever.toml"), sets), file);
}

// A linear FEM cantilever at 30 degrees (L = 100) under a distributed force and a point force
// and moment at `at`.
std::string inclined(const std::string& at) {
  return R"(
[solver]
kind = "static"
linear = true
[[beam]]
name = "b"
start = [1.0, 2.0]
end = [87.60254037844386, 52.0]
EA = 3.0e5
GA = 4.0e4
EI = 2.0e5
[beam.discretization]
method = "fem"
nodes = 401
[[support]]
beam = "b"
at = "start"
fix = ["u", "v", "phi"]
[[load]]
kind = "distributed"
beam = "b"
q = [0.3, -0.7]
[[load]]
beam = "b"
at = )" + at +
         R"(
force = [-2.0, 1.5]
moment = 40.0
)";
}

TEST(StudyReference, TheCantileverClosedFormIsTheTimoshenkoFormulaForEachCasesOwnData) {
  // L = 1000, p = 1 downwards: v(L) = -(p L^4 / (8 EI) + p L^2 / (2 GA_s)), phi(L) = -p L^3 / (6
  // EI). EI = 1e8, GA = 3e6: v = -(1e12 / 8e8 + 1e6 / 6e6) = -(1250 + 1/6), phi = -1e9 / 6e8 =
  // -5/3.
  const ClosedForm a = cantileverWith({"beam.cantilever.EI=1e8", "beam.cantilever.GA=3e6"});
  ASSERT_TRUE(a.applies()) << a.why;
  EXPECT_NEAR(a.values.at("cantilever.end.v"), -1250.1666666666667, 1e-12 * 1250);
  EXPECT_NEAR(a.values.at("cantilever.end.phi"), -1.6666666666666667, 1e-15);
  EXPECT_NEAR(a.values.at("cantilever.end.u"), 0.0, 1e-15);
  // EI = 5e8, GA = 2e7: v = -(1e12 / 4e9 + 1e6 / 4e7) = -(250 + 0.025), phi = -1e9 / 3e9 = -1/3.
  const ClosedForm b = cantileverWith({"beam.cantilever.EI=5e8", "beam.cantilever.GA=2e7"});
  ASSERT_TRUE(b.applies()) << b.why;
  EXPECT_NEAR(b.values.at("cantilever.end.v"), -250.025, 1e-12 * 250);
  EXPECT_NEAR(b.values.at("cantilever.end.phi"), -0.33333333333333333, 1e-15);
  // The scene as written: the paper's -625.041666..., -0.83333...
  const ClosedForm c = cantileverWith({});
  EXPECT_NEAR(c.values.at("cantilever.end.v"), -625.0416666666667, 1e-12 * 625);
  EXPECT_NEAR(c.values.at("cantilever.end.phi"), -0.8333333333333334, 1e-15);
}

TEST(StudyReference, AnInclinedCantileverUnderEndLoadsMatchesAFineFemRun) {
  // Every term of the closed form (axial, shear, bending; distributed, end force, end moment)
  // on a beam at 30 degrees, against linear FEM with 401 nodes (phi converges at second order:
  // ~1e-6 relative here; v and u are nodally exact).
  const Scene scene = parseScene(inclined("\"end\""), "inclined.toml");
  const ClosedForm c = timoshenkoCantilever(scene.spec);
  ASSERT_TRUE(c.applies()) << c.why;
  const CaseResult r = runCase(
      scene, {Metric::parse("b.end.u"), Metric::parse("b.end.v"), Metric::parse("b.end.phi")});
  ASSERT_TRUE(r.ok) << r.message;
  const char* names[] = {"b.end.u", "b.end.v", "b.end.phi"};
  for (int k = 0; k < 3; ++k) {
    const double exact = c.values.at(names[k]);
    EXPECT_GT(std::abs(exact), 1e-3) << names[k];  // every component is exercised
    EXPECT_NEAR(r.values[static_cast<std::size_t>(k)][0], exact, 1e-5 * std::abs(exact))
        << names[k];
  }
}

TEST(StudyReference, TheClosedFormIsRefusedNamingTheSettingWhereItDoesNotHold) {
  const auto refused = [](const std::vector<std::string>& sets) {
    const ClosedForm c = cantileverWith(sets);
    EXPECT_FALSE(c.applies()) << ::testing::PrintToString(sets);
    EXPECT_TRUE(c.values.empty());
    return c.setting;
  };
  EXPECT_EQ(refused({"solver.linear=false"}), "solver.linear");
  EXPECT_EQ(refused({"support.0.at=\"end\""}), "support.0.at");
  EXPECT_EQ(refused({"support.0.fix=[\"u\", \"v\"]"}), "support.0.fix");
  EXPECT_EQ(refused({"load.0.m=1.0"}), "load.0.m");
  // A point load at the free end is part of the closed form, one inside the span is not.
  EXPECT_TRUE(timoshenkoCantilever(parseScene(inclined("\"end\""), "i.toml").spec).applies());
  EXPECT_EQ(timoshenkoCantilever(parseScene(inclined("50.0"), "i.toml").spec).setting, "load.1.at");
}

TEST(StudyReference, LiteralReferenceValuesHoldOnlyForTheFilesOwnPhysicalData) {
  // Literal values are written for the scene's data: a --set or --vary of EI, of the load or
  // of solver.linear makes them wrong, one of the discretisation or the solver's tolerances not.
  std::string text = readSceneText(test::scenepath("cantilever.toml"));
  text = text.substr(0, text.find("[reference]")) +
         "[reference]\n\"cantilever.end.v\" = -625.0416666666667\n";
  const Scene file = parseScene(text, "literal.toml");
  const auto of = [&](const std::vector<std::string>& sets) {
    return closedFormOf(parseScene(text, "literal.toml", sets), file);
  };
  for (const auto& sets :
       std::vector<std::vector<std::string>>{{},
                                             {"beam.cantilever.discretization.nodes=21"},
                                             {"beam.cantilever.discretization.method=fem"},
                                             {"solver.tolerance=1e-6"}}) {
    const ClosedForm c = of(sets);
    ASSERT_TRUE(c.applies()) << c.why;
    EXPECT_EQ(c.values.at("cantilever.end.v"), -625.0416666666667);
  }
  EXPECT_EQ(of({"beam.cantilever.EI=1e8"}).setting, "beam.cantilever.EI");
  EXPECT_EQ(of({"solver.linear=false"}).setting, "solver.linear");
  EXPECT_EQ(of({"load.0.q=[0.0, -2.0]"}).setting, "load.0");
  EXPECT_EQ(of({"beam.cantilever.end=[500.0, 0.0]"}).setting, "beam.cantilever.end");
}

TEST(StudyReference, AClosedFormAndLiteralValuesDoNotMix) {
  std::string text = readSceneText(test::scenepath("cantilever.toml"));
  text += "\"cantilever.end.v\" = -625.0\n";  // after closed_form in [reference]
  EXPECT_THROW(parseScene(text, "mixed.toml"), SceneError);
}

}  // namespace
}  // namespace efgsim
