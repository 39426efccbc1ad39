// `efgsim study --pivot ROW,COLUMN` (tools/study/study_pivot.hpp): pivot.md holds the metric with
// ROW's values as rows and COLUMN's as columns, one table per value of the other settings; its
// cells are the values of study.csv; an argument that does not name two varied settings is
// refused (exit 2) before anything runs or is written. And the Euler-Bernoulli closed form
// (the paper's w_ex of Fig. 6) that `--pivot-cells ratio` divides by.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tests/child_process.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"
#include "tools/study/closed_form.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kSupport = "beam.cantilever.discretization.support";
const std::string kBoundary = "beam.cantilever.discretization.boundary";
const std::string kGauss = "beam.cantilever.discretization.gauss";

struct Outcome {
  int status = -1;
  std::string output;
};

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("efgsim-pivot-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

Outcome study(std::vector<std::string> args) {
  args.insert(args.begin(), {EFGSIM_BINARY, "study"});
  const fs::path log = scratch("log");
  const efgsim::test::Ended e = efgsim::test::wait(efgsim::test::start(args, log));
  fs::remove(log);
  return {e.exited ? e.status : -1, e.output};
}

std::string text(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> cells;
  std::stringstream s(line);
  for (std::string cell; std::getline(s, cell, sep);) cells.push_back(cell);
  return cells;
}

// The tables of a pivot.md: heading ("## ..." and "### ..." above it) -> rows of cells.
std::map<std::string, std::vector<std::vector<std::string>>> tables(const std::string& md) {
  std::map<std::string, std::vector<std::vector<std::string>>> t;
  std::string section, group;
  std::stringstream in(md);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## ", 0) == 0) section = line.substr(3), group.clear();
    if (line.rfind("### ", 0) == 0) group = line.substr(4);
    if (line.rfind("|", 0) != 0) continue;
    std::vector<std::string> cells;
    for (auto c : split(line.substr(1), '|')) {
      while (!c.empty() && c.back() == ' ') c.pop_back();
      while (!c.empty() && c.front() == ' ') c.erase(0, 1);
      cells.push_back(c);
    }
    t[group.empty() ? section : section + " / " + group].push_back(cells);
  }
  return t;
}

std::string g(const char* format, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

TEST(StudyPivot, RowsAreTheFirstSettingsValuesAndColumnsTheSecondsInTheirOrder) {
  const fs::path out = scratch("layout");
  // Rows: the boundary method, the second --vary; columns: the support radius, the first.
  const Outcome r =
      study({efgsim::test::scenepath("cantilever.toml"), "--vary", kSupport + "=1000,200,500",
             "--vary", kBoundary + "=modified,lagrange", "--metric", "cantilever.end.v", "--pivot",
             "boundary,support", "--no-plots", "-o", out.string()});
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string md = text(out / "pivot.md");
  EXPECT_NE(r.output.find(md), std::string::npos) << "the table is printed too:\n" << r.output;
  EXPECT_NE(md.find("Rows: " + kBoundary + "; columns: " + kSupport + "."), std::string::npos)
      << md;
  const auto t = tables(md);
  ASSERT_EQ(t.size(), 1u) << md;
  ASSERT_EQ(t.count("cantilever.end.v"), 1u) << md;
  const auto& rows = t.at("cantilever.end.v");
  ASSERT_EQ(rows.size(), 4u) << md;  // header, separator, two methods
  EXPECT_EQ(rows[0], (std::vector<std::string>{"boundary \\ support", "1000", "200", "500"}));
  EXPECT_EQ(rows[1], (std::vector<std::string>{"---", "---:", "---:", "---:"}));
  EXPECT_EQ(rows[2].front(), "modified");
  EXPECT_EQ(rows[3].front(), "lagrange");
  fs::remove_all(out);
}

TEST(StudyPivot, CellsAreTheValuesOfStudyCsvOneTablePerValueOfTheOtherSettings) {
  const fs::path out = scratch("cells");
  const Outcome r =
      study({efgsim::test::scenepath("cantilever.toml"), "--set",
             "reference.closed_form=euler_bernoulli_cantilever", "--vary", kSupport + "=200,500",
             "--vary", kGauss + "=3,7", "--vary", kBoundary + "=modified,penalty", "--metric",
             "cantilever.end.v", "--reference", "closed", "--no-plots", "-o", out.string()});
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "pivot.md")) << "no --pivot, no pivot.md";
  // study.csv: case, support, gauss, boundary, v, v:error, v:relative_error, ...
  std::map<std::string, std::vector<std::string>> csv;  // "support gauss boundary" -> row
  for (const auto& row : split(text(out / "study.csv"), '\n'))
    if (const auto c = split(row, ','); c.size() > 6 && c[0] != "case")
      csv[c[1] + " " + c[2] + " " + c[3]] = c;
  ASSERT_EQ(csv.size(), 8u);
  // The Euler-Bernoulli tip deflection of the scene: w_ex = p L^4 / (8 EI), p = 1, L = 1000, EI =
  // 2e8.
  const double wex = -1.0 * std::pow(1000.0, 4) / (8.0 * 2.0e8);
  for (const std::string cells : {"value", "ratio", "relative_error"}) {
    const Outcome c = study({"--collect", out.string(), "--pivot", kSupport + ",boundary",
                             "--pivot-cells", cells, "--no-plots"});
    ASSERT_EQ(c.status, 0) << c.output;
    const auto t = tables(text(out / "pivot.md"));
    ASSERT_EQ(t.size(), 2u) << c.output;
    for (const std::string gauss : {"3", "7"}) {
      const std::string title = cells == "value"   ? "cantilever.end.v"
                                : cells == "ratio" ? "cantilever.end.v / reference"
                                                   : "relative error of cantilever.end.v";
      const std::string key = title + " / " + kGauss + " = " + gauss;
      ASSERT_EQ(t.count(key), 1u) << key << " in\n" << c.output;
      const auto& rows = t.at(key);
      ASSERT_EQ(rows.size(), 4u) << c.output;
      EXPECT_EQ(rows[0],
                (std::vector<std::string>{kSupport + " \\ boundary", "modified", "penalty"}));
      for (std::size_t i = 2; i < 4; ++i)
        for (std::size_t j = 1; j < 3; ++j) {
          const auto& row = csv.at(rows[i][0] + " " + gauss + " " + rows[0][j]);
          const double v = std::stod(row[4]);
          const std::string want = cells == "value"   ? g("%.10g", v)
                                   : cells == "ratio" ? g("%.6g", v / wex)
                                                      : g("%.6g", std::stod(row[6]));
          EXPECT_EQ(rows[i][j], want) << key << ", row " << rows[i][0] << ", " << rows[0][j];
        }
    }
  }
  fs::remove_all(out);
}

TEST(StudyPivot, ACaseTheSolverCouldNotFinishIsADashWithItsMessageUnderTheTable) {
  const fs::path out = scratch("failed");
  // One Newton iteration cannot solve the nonlinear cantilever's first load step.
  const Outcome r = study({efgsim::test::scenepath("cantilever.toml"), "--set",
                           "solver.linear=false", "--vary", "solver.max_iterations=1,30", "--vary",
                           kBoundary + "=modified,penalty", "--metric", "cantilever.end.v",
                           "--pivot", "max_iterations,boundary", "--no-plots", "-o", out.string()});
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string md = text(out / "pivot.md");
  const auto rows = tables(md).at("cantilever.end.v");
  ASSERT_EQ(rows.size(), 4u) << md;
  EXPECT_EQ(rows[2], (std::vector<std::string>{"1", "-", "-"})) << md;
  EXPECT_NE(rows[3][1], "-") << md;
  EXPECT_NE(md.find("Case 0 (1, modified): Newton did not converge"), std::string::npos) << md;
  EXPECT_NE(md.find("Case 1 (1, penalty): Newton did not converge"), std::string::npos) << md;
  fs::remove_all(out);
}

TEST(StudyPivot, ArgumentsThatDoNotNameTwoVariedSettingsAreRefusedBeforeAnythingRuns) {
  const fs::path out = scratch("refused");
  const auto refused = [&](std::vector<std::string> args, const std::vector<std::string>& named) {
    const std::vector<std::string> base{efgsim::test::scenepath("cantilever.toml"),
                                        "--vary",
                                        kSupport + "=200,500",
                                        "--vary",
                                        kBoundary + "=modified,penalty",
                                        "--no-plots",
                                        "-o",
                                        out.string()};
    args.insert(args.begin(), base.begin(), base.end());
    if (std::find(args.begin(), args.end(), "--metric") == args.end())
      args.insert(args.end(), {"--metric", "cantilever.end.v"});
    const Outcome r = study(args);
    EXPECT_EQ(r.status, 2) << r.output;
    for (const auto& n : named)
      EXPECT_NE(r.output.find(n), std::string::npos) << n << " in " << r.output;
    EXPECT_FALSE(fs::exists(out)) << r.output;
  };
  refused({"--pivot", "support"}, {"--pivot support: expected ROW,COLUMN"});
  refused({"--pivot", "support,boundary,gauss"},
          {"--pivot support,boundary,gauss: expected ROW,COLUMN"});
  refused({"--pivot", ",boundary"}, {"--pivot ,boundary: expected ROW,COLUMN"});
  refused({"--pivot", "support,gauss"},
          {"--pivot support,gauss: gauss: is not a varied setting", kBoundary});
  refused({"--pivot", "support,port"}, {"--pivot support,port: port: is not a varied setting"});
  refused({"--pivot", "support," + kSupport},
          {"--pivot support," + kSupport + ": " + kSupport + ": rows and columns are the same"});
  refused({"--vary", "solver.kind=static", "--vary", "load.0.kind=distributed", "--pivot",
           "kind,support"},
          {"--pivot kind,support: kind: matches 2 varied settings (solver.kind, load.0.kind)"});
  refused({"--pivot", "support,boundary", "--pivot-cells", "ratios"},
          {"--pivot-cells ratios: expected value, ratio"});
  refused({"--pivot-cells", "ratio"}, {"--pivot-cells ratio: needs --pivot ROW,COLUMN"});
  refused({"--pivot", "support,boundary", "--pivot-cells", "ratio", "--metric", "cantilever.end.v",
           "--metric", "rms:cantilever.end.v"},
          {"--pivot-cells ratio: rms:cantilever.end.v: an rms: metric has no single value"});
}

TEST(StudyPivot, ACollectWithABadPivotWritesNothing) {
  const fs::path out = scratch("collect");
  const Outcome r = study({efgsim::test::scenepath("cantilever.toml"), "--vary",
                           kSupport + "=200,500", "--vary", kBoundary + "=modified,penalty",
                           "--metric", "cantilever.end.v", "--no-plots", "-o", out.string()});
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string md = text(out / "study.md"), csv = text(out / "study.csv");
  const Outcome c = study({"--collect", out.string(), "--pivot", "support,gauss", "--reference",
                           "case:0", "--no-plots"});
  EXPECT_EQ(c.status, 2) << c.output;
  EXPECT_NE(c.output.find("--pivot support,gauss: gauss: is not a varied setting"),
            std::string::npos)
      << c.output;
  EXPECT_FALSE(fs::exists(out / "pivot.md"));
  EXPECT_EQ(text(out / "study.md"), md) << "the study.md of case:0 was written";
  EXPECT_EQ(text(out / "study.csv"), csv);
  fs::remove_all(out);
}

}  // namespace

namespace efgsim {
namespace {

TEST(StudyClosedForm, TheEulerBernoulliCantileverIsTheTimoshenkoFormWithoutShear) {
  // L = 1000, p = 1 downwards, EI = 1e8: v(L) = -p L^4 / (8 EI) = -1250 whatever GA_s is,
  // phi(L) = -p L^3 / (6 EI) = -5/3; the Timoshenko form adds -p L^2 / (2 GA_s) = -1/6.
  const std::string scene = test::scenepath("cantilever.toml");
  const Scene file = loadScene(scene);
  for (const std::string ga : {"3e6", "1e3"}) {
    const std::vector<std::string> sets{"beam.cantilever.EI=1e8", "beam.cantilever.GA=" + ga};
    std::vector<std::string> eb = sets;
    eb.push_back("reference.closed_form=euler_bernoulli_cantilever");
    const ClosedForm b = closedFormOf(loadScene(scene, eb), file);
    ASSERT_TRUE(b.applies()) << b.why;
    EXPECT_NEAR(b.values.at("cantilever.end.v"), -1250.0, 1e-9);
    EXPECT_NEAR(b.values.at("cantilever.end.phi"), -5.0 / 3.0, 1e-12);
    EXPECT_NE(b.source.find("Euler-Bernoulli"), std::string::npos) << b.source;
    const ClosedForm t = closedFormOf(loadScene(scene, sets), file);
    EXPECT_NEAR(t.values.at("cantilever.end.v") - b.values.at("cantilever.end.v"),
                -1e6 / (2.0 * std::stod(ga)), 1e-9);
    EXPECT_EQ(t.values.at("cantilever.end.phi"), b.values.at("cantilever.end.phi"));
  }
  // Where the Timoshenko form does not hold, neither does this one, naming the setting.
  const ClosedForm n = closedFormOf(
      loadScene(scene, {"solver.linear=false", "reference.closed_form=euler_bernoulli_cantilever"}),
      file);
  EXPECT_FALSE(n.applies());
  EXPECT_EQ(n.setting, "solver.linear");
}

}  // namespace
}  // namespace efgsim
