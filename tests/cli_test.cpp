#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/test_support.hpp"

namespace fs = std::filesystem;

namespace {

struct CommandResult {
  int status = -1;
  std::string output;  // stdout and stderr
};

CommandResult runEfgsim(const std::string& args) {
  const std::string cmd = std::string(EFGSIM_BINARY) + " " + args + " 2>&1";
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("efgsim-cli-" + name + "-" +
                                                  std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

}  // namespace

TEST(Cli, RunStaticSceneWritesSummaryWithEndProbes) {
  const fs::path out = tempDir("run");
  const CommandResult r = runEfgsim("run " + efgsim::test::scenepath("cantilever.toml") + " --out " +
                       out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  const double v = j["probes"]["cantilever.end"]["v"];
  EXPECT_LT(v, -600.0);
  EXPECT_EQ(j["probes"]["cantilever.start"]["v"], 0.0);
  EXPECT_EQ(j["dofs"], 30);
  EXPECT_TRUE(fs::exists(out / "deformed.csv"));
  // No temporaries are left behind.
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
  fs::remove_all(out);
}

TEST(Cli, BadInputExitsTwoAndWritesNothing) {
  const fs::path out = tempDir("bad");
  const CommandResult r = runEfgsim("run " + efgsim::test::scenepath("cantilever.toml") +
                       " --set beam.cantilever.discretization.support=100 --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("singular"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  fs::remove_all(out);
}

TEST(Cli, CheckPrintsTheModel) {
  const CommandResult r = runEfgsim("check " + efgsim::test::scenepath("cantilever.toml"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("30 free parameters"), std::string::npos) << r.output;
}

TEST(Cli, HelpIsCompleteForEachSubcommand) {
  CommandResult r = runEfgsim("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("run"), std::string::npos);
  EXPECT_NE(r.output.find("check"), std::string::npos);
  r = runEfgsim("run --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("--set"), std::string::npos);
  EXPECT_NE(r.output.find("--out"), std::string::npos);
  EXPECT_EQ(runEfgsim("frobnicate").status, 2);
}
