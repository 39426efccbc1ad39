// `efgsim study` end to end: the reference a study reports is one that holds for its cases,
// case results are checked against the case they claim to be, and contradictory arguments are
// refused (exit 2) before anything runs.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/child_process.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;

namespace {

struct Outcome {
  int status = -1;
  std::string output;
};

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("efgsim-study-" + name + "-" + std::to_string(::getpid()));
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

std::string cantilever() {
  return efgsim::test::scenepath("cantilever.toml");
}

std::vector<std::vector<std::string>> csvRows(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

TEST(StudyCli, TheClosedFormReferenceIsThatOfEachCasesOwnData) {
  // FEM is nodally exact for the tip deflection of the Timoshenko cantilever, so its error
  // against the closed form of its own EI is round-off: with EI = 1e8 (the scene has 2e8) the
  // old fixed values gave 0.5.
  const fs::path out = scratch("own-data");
  const Outcome r =
      study({cantilever(), "--vary", "beam.cantilever.discretization.nodes=11,21", "--set",
             "beam.cantilever.EI=1e8", "--set", "beam.cantilever.discretization.method=fem",
             "--metric", "cantilever.end.v", "--no-plots", "-o", out.string()});
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rows = csvRows(out / "study.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0][4], "cantilever.end.v:relative_error");
  for (int k = 1; k <= 2; ++k) EXPECT_LT(std::stod(rows[k][4]), 1e-9) << rows[k][2];
  fs::remove_all(out);
}

TEST(StudyCli, ALinearClosedFormIsNotTheReferenceOfANonlinearCase) {
  const fs::path out = scratch("nonlinear");
  const std::vector<std::string> args{cantilever(), "--vary",           "solver.linear=false,true",
                                      "--metric",   "cantilever.end.v", "--no-plots",
                                      "-o",         out.string()};
  std::vector<std::string> closed = args;
  closed.insert(closed.end(), {"--reference", "closed"});
  const Outcome c = study(closed);
  EXPECT_EQ(c.status, 2) << c.output;
  EXPECT_NE(c.output.find("solver.linear"), std::string::npos) << c.output;
  EXPECT_FALSE(fs::exists(out)) << "refused before anything ran";
  const Outcome a = study(args);  // auto: the finest case, saying why
  ASSERT_EQ(a.status, 0) << a.output;
  std::ifstream md(out / "study.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("reference: case 1 (true), the finest"), std::string::npos) << text;
  EXPECT_NE(text.find("solver.linear is false"), std::string::npos) << text;
  fs::remove_all(out);
}

TEST(StudyCli, CollectRefusesACaseResultOfAnotherCase) {
  const fs::path out = scratch("collect");
  const Outcome r = study({cantilever(), "--vary", "beam.cantilever.discretization.nodes=11,21,41",
                           "--metric", "cantilever.end.v", "--no-plots", "-o", out.string()});
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path one = out / "cases/case_0001/case.json", two = out / "cases/case_0002/case.json";
  fs::copy_file(two, one, fs::copy_options::overwrite_existing);
  Outcome c = study({"--collect", out.string(), "--no-plots"});
  EXPECT_EQ(c.status, 2) << c.output;
  EXPECT_NE(c.output.find(one.string() + ": case:"), std::string::npos) << c.output;
  // The case number put right, the overrides still those of case 2.
  nlohmann::json j = nlohmann::json::parse(std::ifstream(one));
  j["case"] = 1;
  std::ofstream(one) << j.dump(2);
  c = study({"--collect", out.string(), "--no-plots"});
  EXPECT_EQ(c.status, 2) << c.output;
  EXPECT_NE(c.output.find(one.string() + ": sets:"), std::string::npos) << c.output;
  fs::remove_all(out);
}

TEST(StudyCli, ContradictoryOrMalformedArgumentsAreRefusedNamingThem) {
  const fs::path out = scratch("args");
  const std::string nodes = "beam.cantilever.discretization.nodes";
  const auto refused = [&](std::vector<std::string> args, const std::vector<std::string>& named) {
    args.insert(args.begin(), cantilever());
    args.insert(args.end(), {"--no-plots", "-o", out.string()});
    const Outcome r = study(args);
    EXPECT_EQ(r.status, 2) << r.output;
    for (const auto& n : named)
      EXPECT_NE(r.output.find(n), std::string::npos) << n << " in " << r.output;
    EXPECT_FALSE(fs::exists(out)) << r.output;
  };
  const std::string m = "cantilever.end.v";
  refused({"--vary", nodes + "=11,21", "--vary", nodes + "=31", "--metric", m},
          {"--vary " + nodes + "=31", "--vary " + nodes + "=11,21"});
  refused({"--vary", nodes + "=11,21", "--vary", "beam.0.discretization.nodes=31", "--metric", m},
          {"--vary beam.0.discretization.nodes", "--vary " + nodes});
  refused({"--vary", nodes + "=11,11", "--metric", m}, {"--vary " + nodes + "=11,11"});
  refused({"--vary", nodes + "=", "--metric", m}, {"--vary " + nodes + "="});
  refused({"--vary", nodes, "--metric", m}, {"--vary " + nodes});
  refused({"--vary", nodes + "=11,", "--metric", m}, {"--vary " + nodes + "=11,"});
  refused({"--vary", nodes + "=11,21", "--metric", m, "--metric", m}, {"--metric " + m});
}

}  // namespace

namespace {

// A value the engine refuses (a non-positive rigidity: the check lives in Model::build, not in
// the loader) is found before any case runs: nothing is written, no case directory appears.
TEST(StudyCli, APhysicallyImpossibleValueIsRefusedBeforeAnyCaseRuns) {
  const fs::path out = scratch("impossible");
  const Outcome r = study({cantilever(), "--vary", "beam.cantilever.EI=1e8,-1", "--metric",
                           "cantilever.end.v", "-o", out.string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("case 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("beam.cantilever.EI"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "a case ran or a plan was written";
  fs::remove_all(out);
}

// Errors of study's command line and of a study directory (InputError, tools/study) print
// "efgsim: WHERE: WHAT" and exit 2, as scene errors do; nothing is written.
TEST(StudyCli, CommandLineErrorsPrintWhereAndWhatAndExitTwo) {
  const fs::path out = scratch("cli-errors");
  Outcome r = study({"--collect", out.string(), "--no-plots"});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(r.output, "efgsim: " + (out / "study.json").string() + ": cannot open\n");
  r = study({cantilever(), "--vary", "beam.cantilever.discretization.nodes=11", "--metric", "x@",
             "--no-plots", "-o", out.string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(
      r.output,
      "efgsim: --metric x@: expected COLUMN@T with a time T >= 0, e.g. spaghetti.end.x@2.5\n");
  const std::string joint = efgsim::test::scenepath("translational_joint.toml");
  r = study({joint, "--vary", "solver.dt=1e-3", "--metric", "contact1", "--reference", "closed",
             "--no-plots", "-o", out.string()});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(r.output, "efgsim: --reference closed: the scene's closed form does not apply: " +
                          joint + " has no [reference]\n");
  EXPECT_FALSE(fs::exists(out)) << r.output;
}

}  // namespace

// The integrator and generalized-alpha's rho_inf are settings like any other: a study varies
// them (string and number values) and reports each case, with generalized-alpha's Newton
// iterations and its residuals as the right-hand-side evaluations. At dt = 1e-3 over 50 steps
// the integrators agree on the spaghetti's end to far better than 1e-4 (RK4's error is
// O(h^4), generalized-alpha's O(h^2) with (omega h)^2 ~ 1e-4 for the lowest modes).
TEST(StudyCli, TheIntegratorAndRhoInfAreVariedLikeAnySetting) {
  const std::string spaghetti = efgsim::test::scenepath("flying_spaghetti.toml");
  const std::string metric = "spaghetti.end.x@0.05";
  struct Variation {
    std::string vary, integrator;
    std::vector<std::string> values;
  };
  for (const Variation& v :
       {Variation{"solver.integrator=rk4,generalized_alpha", "", {"rk4", "generalized_alpha"}},
        Variation{"solver.rho_inf=0.5,1", "generalized_alpha", {"0.5", "1"}}}) {
    SCOPED_TRACE(v.vary);
    const fs::path out = scratch("integrator");
    std::vector<std::string> args{spaghetti,  "--vary", v.vary, "--set",      "solver.t_end=0.05",
                                  "--metric", metric,   "-o",   out.string(), "--no-plots"};
    if (!v.integrator.empty())
      args.insert(args.end(), {"--set", "solver.integrator=" + v.integrator});
    const Outcome r = study(args);
    ASSERT_EQ(r.status, 0) << r.output;
    const auto rows = csvRows(out / "study.csv");
    ASSERT_EQ(rows.size(), 3u);
    const std::vector<std::string>& h = rows[0];
    auto col = [&](const std::string& name) {
      return static_cast<std::size_t>(std::find(h.begin(), h.end(), name) - h.begin());
    };
    ASSERT_LT(col("newton_iterations"), h.size());
    for (std::size_t k = 1; k <= 2; ++k) {
      EXPECT_EQ(rows[k][1], v.values[k - 1]);
      EXPECT_EQ(rows[k][col("status")], "ok");
      EXPECT_EQ(rows[k][col("steps")], "50");
      EXPECT_LT(std::stod(rows[k][col(metric + ":relative_error")]), 1e-4);
      const bool alpha = rows[k][1] != "rk4";
      const long iterations = std::stol(rows[k][col("newton_iterations")]);
      const long rhs = std::stol(rows[k][col("rhs_evaluations")]);
      if (alpha) {
        EXPECT_GE(iterations, 50);
        EXPECT_GE(rhs, iterations + 50);  // one residual per iterate, the converged one too
      } else {
        EXPECT_EQ(iterations, 0);
        EXPECT_EQ(rhs, 200);  // 4 stages a step
      }
    }
    fs::remove_all(out);
  }
}
