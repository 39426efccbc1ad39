#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "render/png_read.hpp"
#include "tests/child_process.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;

namespace {

struct CommandResult {
  int status = -1;
  std::string output;  // stdout and stderr
};

// Runs a shell command line, collecting stdout and stderr and the exit status.
CommandResult runShell(const std::string& line) {
  const std::string cmd = line + " 2>&1";
  CommandResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

CommandResult runEfgsim(const std::string& args) {
  return runShell(std::string(EFGSIM_BINARY) + " " + args);
}

// ffprobe's "width,height,frames" of a movie's video stream.
std::string probe(const fs::path& movie) {
  return runShell(
             "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
             "stream=width,height,nb_read_frames -of csv=p=0 '" +
             movie.string() + "'")
      .output;
}

fs::path tempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("efgsim-cli-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

}  // namespace

TEST(Cli, RunStaticSceneWritesSummaryWithEndProbes) {
  const fs::path out = tempDir("run");
  const CommandResult r =
      runEfgsim("run " + efgsim::test::scenepath("cantilever.toml") + " --out " + out.string());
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
  const CommandResult r =
      runEfgsim("run " + efgsim::test::scenepath("cantilever.toml") +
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
  EXPECT_NE(r.output.find("30 of its 33 parameters (u, v, phi per node), 3 fixed by supports"),
            std::string::npos)
      << r.output;
}

// check prints the model each scene builds: its unknowns by beam and joint, what a run
// evaluates and what it leaves out (a static scene has no mass matrix, a scene without joints
// no sliding coordinates, no end stop is evaluated where no joint has one), and for dynamics
// the step against its limit. It builds what run would, so it refuses what run would.
TEST(Cli, CheckReportsWhatEachSceneModels) {
  auto check = [](const std::string& scene, const std::string& sets = "") {
    return runEfgsim("check " + efgsim::test::scenepath(scene) + sets);
  };
  auto has = [](const CommandResult& r, const std::string& text) {
    return r.output.find(text) != std::string::npos;
  };
  CommandResult r = check("cantilever.toml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r,
                  "not built: mass matrix (static), sliding coordinates (no translational joints), "
                  "end stops (no translational joints)"))
      << r.output;
  EXPECT_FALSE(has(r, "stability:")) << r.output;

  r = check("flying_spaghetti.toml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r, "unknowns: 33 of its 33 parameters")) << r.output;
  EXPECT_TRUE(has(r, "consistent mass matrix 33 x 33, banded LDL^T")) << r.output;
  EXPECT_TRUE(has(r,
                  "not built: sliding coordinates (no translational joints), end stops (no "
                  "translational joints)"))
      << r.output;
  EXPECT_TRUE(has(r, "RK4 limit dt = 0.00694475; dt = 0.001 is 0.144 of it")) << r.output;

  r = check("translational_joint.toml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r,
                  "unknowns: 11 of its 15 parameters (u, v, phi per node), 2 fixed by supports, "
                  "2 dependent (the slider point of joint 'B')"))
      << r.output;
  EXPECT_TRUE(
      has(r, "unknowns: 26 of its 27 parameters (u, v, phi per node), 1 fixed by supports\n"))
      << r.output;
  EXPECT_TRUE(has(r, "unknowns: 1 sliding coordinate xi")) << r.output;
  EXPECT_TRUE(has(r, "unknowns: 38 = 37 free parameters + 1 sliding coordinate\n")) << r.output;
  EXPECT_TRUE(has(r, "xi eliminated, then a rank-1 Woodbury update")) << r.output;
  EXPECT_TRUE(has(r, "its end stop's force")) << r.output;
  EXPECT_FALSE(has(r, "not built")) << r.output;

  r = check("translational_joint.toml", " --set joint.B.end_stop.enabled=false");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r, "not built: end stops (no joint has one)")) << r.output;
  EXPECT_FALSE(has(r, "its end stop's force")) << r.output;

  r = check("translational_joint.toml", " --set solver.dt=auto");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r, "solver: dynamic, RK4, dt = 0.00504148 (auto)")) << r.output;

  r = check("translational_joint.toml", " --set solver.kind=static");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(has(r, "joint.B: a joint needs solver.kind = \"dynamic\"")) << r.output;
  r = check("flying_spaghetti.toml", " --set beam.spaghetti.rhoI=0");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(has(r, "beam.spaghetti.rhoI: a dynamic scene needs rhoI > 0")) << r.output;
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

namespace {

std::vector<std::vector<double>> readCsv(const fs::path& p, std::vector<std::string>& header) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) header.push_back(c);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) r.push_back(std::stod(c));
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST(Cli, DynamicRunWritesHistoryAndSummary) {
  const fs::path out = tempDir("dyn");
  const CommandResult r = runEfgsim("run " + efgsim::test::scenepath("flying_spaghetti.toml") +
                                    " --set solver.t_end=3 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::vector<std::string> header;
  const auto rows = readCsv(out / "history.csv", header);
  const std::vector<std::string> first{
      "t",   "E_kin", "E_strain", "E_stop",         "W_ext",          "E_total",
      "P_x", "P_y",   "H_z",      "spaghetti.cm_x", "spaghetti.cm_y", "spaghetti.start.x"};
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(header.at(i), first[i]);
  EXPECT_EQ(header.back(), "spaghetti.end.phi");
  ASSERT_EQ(rows.size(), 1501u);  // t = 0 and every 2nd step of 3000 (thinned to <= 2000)
  EXPECT_DOUBLE_EQ(rows.back()[0], 3.0);
  for (const auto& row : rows) ASSERT_EQ(row.size(), header.size());
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["steps"], 3000);
  EXPECT_EQ(j["rhs_evals"], 12000);
  EXPECT_EQ(j["dofs"], 33);
  EXPECT_GT(j["steps_per_s"].get<double>(), 0.0);
  EXPECT_LT(j["max_energy_drift_no_load"].get<double>(), 1e-6);
  fs::remove_all(out);
}

// summary.json's contact records (events, issue 14): each engagement of the joint's stop with
// its start and end, its deepest point and when, the impulse and the base step it began in,
// consistent with each other and with the spring: peak_force = k peak_penetration, k set here.
TEST(Cli, SummaryRecordsEachContactsDepthPeakAndImpulse) {
  const fs::path out = tempDir("contacts");
  const double k = 2e9, dt = 1e-3;
  const CommandResult r = runEfgsim(
      "run " + efgsim::test::scenepath("translational_joint.toml") +
      " --set solver.t_end=1.5 --set joint.B.end_stop.stiffness=2e9 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(", impulse "), std::string::npos) << r.output;
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_GE(j["contacts"].size(), 1u) << j.dump(1);
  for (const auto& c : j["contacts"]) {
    for (const char* key : {"joint", "end", "start_time", "end_time", "peak_force",
                            "peak_penetration", "t_peak", "impulse", "step"})
      ASSERT_TRUE(c.contains(key)) << key << " in " << c.dump();
    EXPECT_EQ(c["joint"], "B");
    if (c["end_time"].is_null()) continue;  // still engaged at t_end
    const double start = c["start_time"], end = c["end_time"], peak = c["t_peak"];
    const double force = c["peak_force"], depth = c["peak_penetration"];
    EXPECT_GT(end, start) << c.dump();
    EXPECT_GE(peak, start) << c.dump();
    EXPECT_LE(peak, end) << c.dump();
    EXPECT_GT(depth, 0.0) << c.dump();
    EXPECT_NEAR(force, k * depth, 1e-12 * force) << c.dump();
    EXPECT_GT(c["impulse"].get<double>(), 0.0) << c.dump();
    // A contact of 28 us against k = 2e9 is the spring's half period: the force a half sine,
    // F sin(pi (t - start) / T), its integral 2 F T / pi and its peak at the middle. The slow
    // forces (torque, the rail's bending) change little over it: measured within 3e-4.
    const double T = end - start, pi = std::acos(-1.0);
    EXPECT_NEAR(c["impulse"].get<double>(), 2.0 * force * T / pi, 1e-3 * 2.0 * force * T / pi)
        << c.dump();
    EXPECT_NEAR(peak, start + 0.5 * T, 1e-3 * T) << c.dump();
    // Began in base step n: (n - 1) dt < start <= n dt.
    const long n = c["step"];
    EXPECT_GT(start, static_cast<double>(n - 1) * dt - 1e-12) << c.dump();
    EXPECT_LE(start, static_cast<double>(n) * dt + 1e-12) << c.dump();
  }
  fs::remove_all(out);
}

TEST(Cli, DynamicBlowUpExitsThreeAndKeepsAValidHistory) {
  const fs::path out = tempDir("blow");
  const CommandResult r = runEfgsim("run " + efgsim::test::scenepath("flying_spaghetti.toml") +
                                    " --set solver.dt=0.05 --out " + out.string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("try solver.dt"), std::string::npos) << r.output;
  std::vector<std::string> header;
  const auto rows = readCsv(out / "history.csv", header);
  ASSERT_GE(rows.size(), 1u);
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), header.size());
    for (double v : row) EXPECT_TRUE(std::isfinite(v));
  }
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "failed");
  EXPECT_LT(j["failure"]["suggested_dt"].get<double>(), 0.05);
  fs::remove_all(out);
}

// The same scene and binary give a bit-identical history: the joint with RK4 and end stops,
// and the adaptive Dormand-Prince pair, whose step sizes depend on every bit of the state.
TEST(Cli, HistoryIsBitIdenticalRunToRun) {
  for (const std::string args :
       {"translational_joint.toml --set solver.t_end=1.5",
        "flying_spaghetti.toml --set solver.t_end=3 --set solver.integrator=dopri5"}) {
    std::string first;
    for (int run = 0; run < 2; ++run) {
      const fs::path out = tempDir("det" + std::to_string(run));
      const CommandResult r =
          runEfgsim("run " + efgsim::test::scenepath(args) + " --out " + out.string());
      ASSERT_EQ(r.status, 0) << r.output;
      std::ifstream in(out / "history.csv", std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
      ASSERT_GT(bytes.size(), 1000u);
      if (run == 0)
        first = bytes;
      else
        EXPECT_TRUE(bytes == first) << "history.csv differs between two runs of " << args;
      fs::remove_all(out);
    }
  }
}

// efgsim render writes one frame per 1/(fps * speed) of simulated time (files and frame
// counts only: the suite never asserts on pixels).
TEST(Cli, RenderWritesOneFramePerInterval) {
  const fs::path out = tempDir("render");
  const CommandResult r =
      runEfgsim("render " + efgsim::test::scenepath("translational_joint.toml") +
                " --set solver.t_end=0.5 --fps 10 --size 320x180 --png -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  int frames = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().extension(), ".png") << e.path();
    ++frames;
  }
  EXPECT_EQ(frames, 6);  // t = 0, 0.1, ..., 0.5
  fs::remove_all(out);
  // The MP4 holds the same frames, at the requested size and duration (ffprobe's count).
  const fs::path movie =
      fs::temp_directory_path() / ("efgsim-cli-" + std::to_string(::getpid()) + ".mp4");
  const CommandResult m =
      runEfgsim("render " + efgsim::test::scenepath("flying_spaghetti.toml") +
                " --set solver.t_end=1 --fps 20 --size 320x180 -o " + movie.string());
  ASSERT_EQ(m.status, 0) << m.output;
  const std::string info = probe(movie);
  EXPECT_EQ(info.substr(0, 10), "320,180,21") << info;  // t = 0 .. 1 at 20 fps
  fs::remove(movie);
  const CommandResult bad = runEfgsim("render " + efgsim::test::scenepath("cantilever.toml") +
                                      " -o " + out.string() + " --png");
  EXPECT_EQ(bad.status, 2) << bad.output;  // a static scene cannot be rendered as a motion
}

// Missing tools and unwritable outputs are found before simulating, said clearly, and leave
// no file behind.
TEST(Cli, RenderChecksFfmpegAndTheOutputFirst) {
  const fs::path movie =
      fs::temp_directory_path() / ("efgsim-noff-" + std::to_string(::getpid()) + ".mp4");
  const CommandResult none =
      runShell("env PATH=/nonexistent " + std::string(EFGSIM_BINARY) + " render " +
               efgsim::test::scenepath("flying_spaghetti.toml") + " -o " + movie.string());
  EXPECT_EQ(none.status, 1) << none.output;
  EXPECT_NE(none.output.find("ffmpeg is not on PATH"), std::string::npos) << none.output;
  EXPECT_FALSE(fs::exists(movie));
  const CommandResult r = runEfgsim("render " + efgsim::test::scenepath("flying_spaghetti.toml") +
                                    " -o /proc/efgsim-cannot-write/frames --png");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("cannot create output directory"), std::string::npos) << r.output;
}

// Ctrl-C during a render finishes a playable movie with the frames drawn so far, says so and
// exits 130; ffprobe counts those frames.
TEST(Cli, InterruptedRenderLeavesAPlayableMovie) {
  const fs::path dir = tempDir("int"), movie = dir / "movie.mp4";
  fs::create_directories(dir);
  const efgsim::test::Child c = efgsim::test::start(
      {EFGSIM_BINARY, "render", efgsim::test::scenepath("flying_spaghetti.toml"), "--fps", "60",
       "--speed", "4", "--size", "640x360", "-o", movie.string()},
      dir / "log");
  // The signal comes once ffmpeg has written some of the movie (its hidden temporary beside the
  // target has grown), not after a fixed time: on a loaded machine two seconds may not reach
  // the first frame.
  auto encoding = [&] {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().filename().string()[0] == '.' && fs::file_size(e.path(), ec) > 0) return true;
    return false;
  };
  ASSERT_TRUE(efgsim::test::waitFor(c, encoding));
  ::kill(c.pid, SIGINT);
  const efgsim::test::Ended e = efgsim::test::wait(c);
  ASSERT_TRUE(e.exited) << "signal " << e.signal;
  ASSERT_EQ(e.status, 130) << e.output;
  EXPECT_NE(e.output.find("interrupted"), std::string::npos) << e.output;
  const std::string info = probe(movie);
  const int frames = std::atoi(info.substr(info.rfind(',') + 1).c_str());
  EXPECT_GT(frames, 0) << info;
  EXPECT_LT(frames, 3601) << "the whole movie would be 3601 frames";
  fs::remove_all(dir);
}

// --at writes one PNG per requested time, named by the time.
TEST(Cli, RenderAtRequestedTimes) {
  const fs::path out = tempDir("at");
  const CommandResult r =
      runEfgsim("render " + efgsim::test::scenepath("translational_joint.toml") +
                " --at 1.35,0.5,2.5 --set solver.t_end=2.5 --size 320x180 -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* name : {"t_0.5.png", "t_1.35.png", "t_2.5.png"})
    EXPECT_TRUE(fs::exists(out / name)) << name << "\n" << r.output;
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(out)) ++files;
  EXPECT_EQ(files, 3);
  fs::remove_all(out);
  EXPECT_EQ(runEfgsim("render " + efgsim::test::scenepath("translational_joint.toml") +
                      " --at 9 -o " + out.string())
                .status,
            2);
}

// efgsim compare: 0 when the images match, 1 when they differ (a 1 % change of EI, seen at
// t = 1.35 with a fixed view), 2 on error (a missing file).
TEST(Cli, CompareExitCodes) {
  const fs::path a = tempDir("cmpa"), b = tempDir("cmpb");
  const std::string common =
      " --at 1.35 --size 320x180 --no-overlay --set view.centre=[8,2] --set view.width=24 -o ";
  ASSERT_EQ(runEfgsim("render " + efgsim::test::scenepath("translational_joint.toml") + common +
                      a.string())
                .status,
            0);
  ASSERT_EQ(runEfgsim("render " + efgsim::test::scenepath("translational_joint.toml") + common +
                      b.string() + " --set beam.M.EI=50.5")
                .status,
            0);
  EXPECT_EQ(runEfgsim("compare " + a.string() + " " + a.string()).status, 0);
  const CommandResult d = runEfgsim("compare " + a.string() + " " + b.string() + " --json");
  EXPECT_EQ(d.status, 1) << d.output;
  EXPECT_NE(d.output.find("\"match\":false"), std::string::npos) << d.output;
  EXPECT_EQ(runEfgsim("compare " + a.string() + "/t_1.35.png " + b.string() + "/none.png").status,
            2);
  fs::remove_all(a);
  fs::remove_all(b);
}

namespace {

nlohmann::json readSummary(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

std::string dtSet(double dt) {
  char buf[64];
  std::snprintf(buf, sizeof buf, " --set solver.dt=%.17g", dt);
  return buf;
}

}  // namespace

// solver.dt = "auto": summary.json records the step used (0.7 of the limit at t = 0, which it
// records too) and that it was automatic; a fixed step 1 % above that limit is warned about on
// stderr before the run, naming the estimate, and the run then stops with the blow-up error
// (exit 3, the history free of NaN); 1 % below it runs the whole scene without a warning.
TEST(Cli, StepAboveTheStabilityLimitIsWarnedBeforeRunning) {
  const std::string scene = efgsim::test::scenepath("flying_spaghetti.toml");
  const fs::path out = tempDir("auto");
  CommandResult r = runEfgsim("run " + scene +
                              " --set solver.dt=auto --set solver.t_end=0.1 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("solver.dt = \"auto\": dt = "), std::string::npos) << r.output;
  const auto j = readSummary(out);
  const double limit = j["stable_dt_at_start"].get<double>(), dt = j["dt"].get<double>();
  EXPECT_TRUE(j["dt_auto"].get<bool>());
  EXPECT_DOUBLE_EQ(dt, 0.7 * limit);
  EXPECT_NEAR(limit * j["omega_max_at_start"].get<double>(), 2.0 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(j["steps"].get<long>(), static_cast<long>(std::ceil(0.1 / dt)));

  r = runEfgsim("run " + scene + dtSet(1.01 * limit) + " --out " + out.string());
  EXPECT_EQ(r.status, 3) << r.output;
  char named[64];
  std::snprintf(named, sizeof named, "stability limit dt = %.6g estimated at t = 0", limit);
  const auto warning = r.output.find("warning: solver.dt = ");
  ASSERT_NE(warning, std::string::npos) << r.output;
  EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
  EXPECT_LT(warning, r.output.find("the run failed: ")) << r.output;
  std::vector<std::string> header;
  for (const auto& row : readCsv(out / "history.csv", header))
    for (double v : row) ASSERT_TRUE(std::isfinite(v));
  EXPECT_EQ(readSummary(out)["status"], "failed");

  r = runEfgsim("run " + scene + dtSet(0.99 * limit) + " --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  EXPECT_FALSE(readSummary(out)["dt_auto"].get<bool>());
  fs::remove_all(out);

  // render says the same before it simulates
  const fs::path frames = tempDir("autor");
  r = runEfgsim("render " + scene + dtSet(1.01 * limit) + " --at 0 --size 160x90 -o " +
                frames.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
  fs::remove_all(frames);
}

// --- issue 19: output times, failed histories, inspect's scripts and checkpoints ---

namespace {

std::string writeText(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
  return file.string();
}

}  // namespace

// An output interval far below the step gives a row at every step, said on stderr, and costs
// nothing: the next output time comes from a count, not a sum (next += 1e-300 never moved and
// the run hung, deaf to SIGINT and SIGTERM; 1e-9 took 1e6 additions a step).
TEST(Cli, AnOutputIntervalBelowTheStepGivesARowAtEveryStepPromptly) {
  const fs::path out = tempDir("odt");
  for (const char* odt : {"1e-300", "1e-9"}) {
    const CommandResult r =
        runShell("timeout -s KILL 60 " + std::string(EFGSIM_BINARY) + " run " +
                 efgsim::test::scenepath("flying_spaghetti.toml") +
                 " --set solver.t_end=2 --set solver.output_dt=" + odt + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << odt << ": " << r.output;
    EXPECT_NE(r.output.find("below the step dt = 0.001"), std::string::npos) << r.output;
    std::vector<std::string> header;
    const auto rows = readCsv(out / "history.csv", header);
    ASSERT_EQ(rows.size(), 2001u) << odt;  // t = 0 and each of the 2000 steps
    for (std::size_t k = 1; k < rows.size(); ++k) ASSERT_GT(rows[k][0], rows[k - 1][0]) << k;
    EXPECT_LT(readSummary(out)["wall_s"].get<double>(), 5.0) << odt;
  }
  fs::remove_all(out);
}

// A failed run's history ends with the last good state once (it was written again after the
// failure when the loop had written it already).
TEST(Cli, AFailedRunsHistoryEndsWithTheLastGoodStateOnce) {
  const fs::path out = tempDir("failrow");
  for (const char* odt : {"0", "0.01", "0.02"}) {
    const CommandResult r =
        runEfgsim("run " + efgsim::test::scenepath("flying_spaghetti.toml") +
                  " --set solver.dt=0.01 --set solver.output_dt=" + odt + " --out " + out.string());
    ASSERT_EQ(r.status, 3) << r.output;
    std::vector<std::string> header;
    const auto rows = readCsv(out / "history.csv", header);
    ASSERT_GE(rows.size(), 2u);
    for (std::size_t k = 1; k < rows.size(); ++k)
      EXPECT_GT(rows[k][0], rows[k - 1][0]) << odt << ": row " << k;
    EXPECT_EQ(readSummary(out)["history_rows"].get<std::size_t>(), rows.size()) << odt;
    EXPECT_EQ(rows.back()[0], readSummary(out)["t_end"].get<double>()) << odt;
  }
  fs::remove_all(out);
}

// More frames than a render can hold are refused before anything is simulated (--speed 1e300
// overflowed the frame count: 0 frames and exit 0).
TEST(Cli, RenderRefusesMoreFramesThanItCanHold) {
  const fs::path out = tempDir("speed");
  for (const char* speed : {"1e300", "1e6"}) {
    const CommandResult r = runEfgsim("render " + efgsim::test::scenepath("flying_spaghetti.toml") +
                                      " --speed " + speed + " --png -o " + out.string());
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--speed"), std::string::npos) << r.output;
  }
  fs::remove_all(out);
}

// inspect's scripts: a directory is refused (it ran nothing and exited 0), a leading UTF-8 byte
// order mark is not part of the first command, and a control byte is shown escaped with the
// whole line (a NUL cut the message at it).
TEST(Cli, InspectScriptsAreReadAsTheUserWroteThem) {
  const std::string scene = efgsim::test::scenepath("flying_spaghetti.toml");
  const fs::path dir = tempDir("scripts");
  fs::create_directories(dir);
  CommandResult r = runEfgsim("inspect " + scene + " --script " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(dir.string() + ": is a directory"), std::string::npos) << r.output;

  r = runEfgsim("inspect " + scene + " --script " +
                writeText(dir / "bom.txt", "\xEF\xBB\xBFstep 2\nstate\n"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("step 2 (+2 steps"), std::string::npos) << r.output;

  r = runEfgsim("inspect " + scene + " --script " +
                writeText(dir / "nul.txt", std::string("ste\0p 1 tail\n", 13)));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("'ste\\x00p 1 tail'"), std::string::npos) << r.output;
  r = runEfgsim("inspect " + scene + " --script " + writeText(dir / "esc.txt", "step \x1b[31m1\n"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("'step \\x1b[31m1'"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// A scene error echoes a --set value with its control bytes escaped, not sent to the terminal.
TEST(Cli, ASceneErrorShowsControlBytesEscaped) {
  const CommandResult r = runEfgsim("run " + efgsim::test::scenepath("flying_spaghetti.toml") +
                                    " --set \"solver.dt=x$(printf '\\033')[31m\"");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("solver.dt=x\\x1b[31m"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << r.output;
}

// `load` of a checkpoint no run can have written exits 2 naming the file and the field
// (t_base 2^30 made the next step "reach t_end").
TEST(Cli, InspectLoadRefusesAnImpossibleCheckpointByField) {
  const std::string scene = efgsim::test::scenepath("translational_joint.toml");
  const fs::path dir = tempDir("ckpt");
  fs::create_directories(dir);
  const std::string ckpt = (dir / "c.json").string();
  CommandResult r = runEfgsim("inspect " + scene + " --script " +
                              writeText(dir / "save.txt", "step 20\nsave " + ckpt + "\n"));
  ASSERT_EQ(r.status, 0) << r.output;
  nlohmann::json j;
  {
    std::ifstream in(ckpt);
    j = nlohmann::json::parse(in);
  }
  j["simulator"]["t_base"] = "0x1p+30";
  std::ofstream(ckpt) << j.dump();
  r = runEfgsim("inspect " + scene + " --script " +
                writeText(dir / "load.txt", "load " + ckpt + "\nstep 1\n"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(ckpt + ": simulator.t_base: "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("reached t_end"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// scenes/pendulum.toml through the commands: check lists gravity and the named support, run
// writes E_gravity and the pivot's reaction columns (and a scene without gravity has neither),
// render makes an MP4 of it.
TEST(Cli, PendulumRunsChecksAndRendersWithGravity) {
  const std::string scene = efgsim::test::scenepath("pendulum.toml");
  const CommandResult c = runEfgsim("check " + scene);
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_NE(c.output.find("gravity: g = (0, -9.81) on rhoA and 0 point masses"), std::string::npos)
      << c.output;
  EXPECT_NE(c.output.find("reactions in history.csv (dynamic): supports 'pivot'"),
            std::string::npos)
      << c.output;
  const CommandResult none = runEfgsim("check " + efgsim::test::scenepath("flying_spaghetti.toml"));
  EXPECT_EQ(none.output.find("gravity:"), std::string::npos) << none.output;

  const fs::path out = tempDir("pendulum");
  const CommandResult r =
      runEfgsim("run " + scene + " --set solver.t_end=0.1 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(out / "history.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "t,E_kin,E_strain,E_stop,W_ext,E_total,P_x,P_y,H_z,E_gravity,rod.cm_x,rod.cm_y,"
            "rod.start.x,rod.start.y,rod.start.phi,rod.end.x,rod.end.y,rod.end.phi,"
            "pivot.reaction_x,pivot.reaction_y,pivot.reaction_moment");
  std::ifstream sj(out / "summary.json");
  const auto j = nlohmann::json::parse(sj);
  EXPECT_LT(j["final"]["E_gravity"].get<double>(), 0.0);  // the rod has fallen
  fs::remove_all(out);

  const fs::path movie =
      fs::temp_directory_path() / ("efgsim-pendulum-" + std::to_string(::getpid()) + ".mp4");
  const CommandResult m = runEfgsim(
      "render " + scene + " --set solver.t_end=0.5 --fps 10 --size 320x180 -o " + movie.string());
  ASSERT_EQ(m.status, 0) << m.output;
  EXPECT_EQ(probe(movie).substr(0, 9), "320,180,6") << probe(movie);  // t = 0 .. 0.5 at 10 fps
  fs::remove(movie);
}

// --- issue 17: the scale bar and the grid reach efgsim render's frames ---

namespace {

// The frame `efgsim COMMON DIR EXTRA` writes as DIR/t_0.png (COMMON ends in "-o "), read back;
// DIR is a fresh temporary directory named `name`, removed again.
efgsim::render::Image frameAtZero(const std::string& common, const std::string& name,
                                  const std::string& extra) {
  const fs::path out = tempDir(name);
  const CommandResult r = runEfgsim(common + out.string() + extra);
  EXPECT_EQ(r.status, 0) << r.output;
  efgsim::render::Image image = efgsim::render::readPng(out / "t_0.png");
  fs::remove_all(out);
  return image;
}

}  // namespace

// The joint at t = 0 in the view centred at (8, 2), 24 wide, at 320 x 180 (13.33 pixels per
// unit, spacing 5): --grid draws the vertical line x = 5 at pixel x = 120 in a row clear of
// the mechanism (y = 5.75), and [view] grid = true the same frame; the default frame has no
// grid, and scale_bar = false changes only its lower left corner.
TEST(Cli, RenderGridAndScaleBarFollowTheOptionAndTheView) {
  const std::string common = "render " + efgsim::test::scenepath("translational_joint.toml") +
                             " --at 0 --size 320x180 --no-overlay --set view.centre=[8,2] "
                             "--set view.width=24 -o ";
  auto frame = [&](const std::string& name, const std::string& extra) {
    return frameAtZero(common, name, extra);
  };
  const auto plain = frame("gplain", ""), grid = frame("ggrid", " --grid"),
             viewGrid = frame("gview", " --set view.grid=true"),
             noBar = frame("gnobar", " --set view.scale_bar=false");
  ASSERT_EQ(plain.width, 320);
  auto red = [](const efgsim::render::Image& im, int x, int y) {
    return static_cast<int>(im.rgba[4 * (static_cast<std::size_t>(y) * im.width + x)]);
  };
  const int row = 40;
  double sum = 0, weight = 0;
  for (int x = 114; x <= 126; ++x) {
    EXPECT_EQ(red(plain, x, row), 255) << x;
    sum += (255 - red(grid, x, row)) * (x + 0.5);
    weight += 255 - red(grid, x, row);
  }
  ASSERT_GT(weight, 0);
  EXPECT_NEAR(sum / weight, 120.0, 0.5);
  EXPECT_EQ(grid.rgba, viewGrid.rgba);
  int corner = 0, elsewhere = 0;
  for (int y = 0; y < plain.height; ++y)
    for (int x = 0; x < plain.width; ++x)
      for (int ch = 0; ch < 3; ++ch) {
        const std::size_t i = 4 * (static_cast<std::size_t>(y) * plain.width + x) + ch;
        if (plain.rgba[i] == noBar.rgba[i]) continue;
        ++(x < plain.width / 3 && y > plain.height - plain.height / 10 ? corner : elsewhere);
        break;
      }
  EXPECT_GT(corner, 50);
  EXPECT_EQ(elsewhere, 0);
}

// --no-overlay leaves out the whole overlay: the joint at t = 0 in a fixed view (the beams
// along y = 0, 26 pixels below the centre at 320 x 180) has a blank top band (rows 0-49, the
// panel at the top left and the time label and legend at the top right) without it, and the
// overlay's pixels in both corners of that band with it. The scale bar stays in both.
TEST(Cli, NoOverlayLeavesNoPanelTimeLabelOrLegend) {
  const std::string common = "render " + efgsim::test::scenepath("translational_joint.toml") +
                             " --at 0 --size 320x180 --set view.centre=[8,2] "
                             "--set view.width=24 -o ";
  auto frame = [&](const std::string& name, const std::string& extra) {
    return frameAtZero(common, name, extra);
  };
  const auto with = frame("ovon", ""), without = frame("ovoff", " --no-overlay");
  ASSERT_EQ(without.width, 320);
  ASSERT_EQ(with.width, 320);
  // Pixels of the band [x0, x1) x [0, 50) that are not white.
  auto marked = [](const efgsim::render::Image& im, int x0, int x1) {
    int n = 0;
    for (int y = 0; y < 50; ++y)
      for (int x = x0; x < x1; ++x)
        for (int ch = 0; ch < 3; ++ch)
          if (im.rgba[4 * (static_cast<std::size_t>(y) * im.width + x) + ch] != 255) {
            ++n;
            break;
          }
    return n;
  };
  EXPECT_EQ(marked(without, 0, 320), 0);
  EXPECT_GT(marked(with, 0, 110), 1000);   // the state panel, 110 x 70 pixels at this size
  EXPECT_GT(marked(with, 260, 320), 500);  // the time label and legend, 55 pixels wide
  // The scale bar's corner (lower left) is drawn in both.
  auto corner = [](const efgsim::render::Image& im) {
    int n = 0;
    for (int y = 160; y < 180; ++y)
      for (int x = 0; x < 100; ++x)
        n += im.rgba[4 * (static_cast<std::size_t>(y) * im.width + x)] < 255;
    return n;
  };
  EXPECT_GT(corner(without), 20);
  EXPECT_EQ(corner(without), corner(with));
}

// Generalized-alpha: `run` names it and writes its coefficients, its Newton settings and
// counts beside the keys every run writes (each residual is one right-hand side); `check` says
// what each Newton iteration evaluates and what the first steps did. The coefficients are
// Chung and Hulbert's for rho_inf = 0.9: alpha_m = 0.8 / 1.9, alpha_f = 0.9 / 1.9,
// gamma = 1/2 - alpha_m + alpha_f, beta = (1 - alpha_m + alpha_f)^2 / 4.
TEST(Cli, GeneralizedAlphaRunAndCheckSayWhatItDid) {
  const std::string scene = efgsim::test::scenepath("flying_spaghetti.toml") +
                            " --set solver.integrator=generalized_alpha --set solver.t_end=0.04";
  const fs::path out = tempDir("alpha");
  const CommandResult r = runEfgsim("run " + scene + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("40 steps of generalized-alpha"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("newton: "), std::string::npos) << r.output;
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  const double am = 0.8 / 1.9, af = 0.9 / 1.9;
  EXPECT_EQ(j["integrator"], "generalized-alpha");
  EXPECT_EQ(j["rho_inf"], 0.9);
  EXPECT_NEAR(j["alpha_m"].get<double>(), am, 1e-15);
  EXPECT_NEAR(j["alpha_f"].get<double>(), af, 1e-15);
  EXPECT_NEAR(j["gamma"].get<double>(), 0.5 - am + af, 1e-15);
  EXPECT_NEAR(j["beta"].get<double>(), 0.25 * (1 - am + af) * (1 - am + af), 1e-15);
  EXPECT_EQ(j["newton_tolerance"], 1e-9);
  EXPECT_EQ(j["newton_max_iterations"], 30);
  EXPECT_EQ(j["newton_update"], "modified");
  EXPECT_FALSE(j.contains("rtol"));
  EXPECT_EQ(j["steps"], 40);
  EXPECT_EQ(j["history_rows"], 41);  // constant steps: every step up to 2000 rows
  const auto& n = j["newton"];
  EXPECT_EQ(n["steps"], 40);
  EXPECT_EQ(j["rhs_evals"], n["residuals"]);
  EXPECT_GE(n["iterations"].get<long>(), 40);  // the predictor never solves a step exactly
  // One residual per iterate of each step, its converged one included.
  EXPECT_GE(n["residuals"].get<long>(), n["iterations"].get<long>() + 40);
  EXPECT_GE(n["factorizations"].get<long>(), 1);
  EXPECT_EQ(n["tangents"], n["factorizations"]);
  EXPECT_DOUBLE_EQ(n["iterations_per_step"].get<double>(), n["iterations"].get<double>() / 40);
  fs::remove_all(out);

  const CommandResult c = runEfgsim("check " + scene);
  ASSERT_EQ(c.status, 0) << c.output;
  for (const char* text :
       {"generalized-alpha (implicit; rho_inf = 0.9: alpha_m = 0.421053, alpha_f = 0.473684, "
        "beta = 0.277008, gamma = 0.552632)",
        "evaluates R (one right-hand side, as one RK4 stage)", "dense 33 x 33 iteration matrix",
        "modified Newton", "tolerance = 1e-09", "newton: measured over the first 40 steps",
        "dt may exceed the explicit limit"})
    EXPECT_NE(c.output.find(text), std::string::npos) << text << "\n" << c.output;
}

// Above RK4's stability limit (6.94e-3 on the spaghetti at t = 0) RK4 is warned about and blows
// up; generalized-alpha is implicit: a note with the explicit limit for information, and the
// run completes with its energy bounded (E_total = E_kin + E_strain - W_ext stays near 0).
TEST(Cli, GeneralizedAlphaStepsBeyondTheExplicitLimitWithANote) {
  const std::string scene = efgsim::test::scenepath("flying_spaghetti.toml") +
                            " --set solver.t_end=0.05 --set solver.dt=0.01";
  const fs::path out = tempDir("alpha-dt");
  const CommandResult rk4 = runEfgsim("run " + scene + " --out " + out.string());
  EXPECT_EQ(rk4.status, 3) << rk4.output;
  EXPECT_NE(rk4.output.find("warning: solver.dt = 0.01 exceeds"), std::string::npos);
  const CommandResult alpha = runEfgsim(
      "run " + scene + " --set solver.integrator=generalized_alpha --out " + out.string());
  ASSERT_EQ(alpha.status, 0) << alpha.output;
  EXPECT_EQ(alpha.output.find("warning"), std::string::npos) << alpha.output;
  EXPECT_NE(alpha.output.find("note: solver.dt = 0.01 exceeds the explicit RK4 stability limit "
                              "dt = 0.00694"),
            std::string::npos)
      << alpha.output;
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_LT(std::abs(j["final"]["E_total"].get<double>()),
            1e-3 * j["final"]["W_ext"].get<double>());
  fs::remove_all(out);
}
