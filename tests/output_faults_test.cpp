// Faults while writing (docs/reliability.md): an output that cannot be written, a file-size
// limit (ulimit -f), a full disk (a small tmpfs), ffmpeg killed mid-movie, Ctrl-C at any
// moment. Each must end with a clear message and a non-zero status, leave no file half written
// under its final name (no temporaries either), and keep what was complete: the history rows
// up to the fault stay a readable CSV. Faults are triggered at observed events (a file
// appears, a child process starts), never after a fixed time.
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/mount.h>
#include <unistd.h>

#include "tests/child_process.hpp"
#include "tests/fault_support.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using efgsim::test::Child;
using efgsim::test::Ended;
using namespace efgsim::test;

namespace {

const std::string kBinary = EFGSIM_BINARY;

std::string scene(const std::string& name) {
  return efgsim::test::scenepath(name);
}

Ended run(const std::vector<std::string>& args, const fs::path& log, long limitKiB = 0) {
  std::vector<std::string> argv{kBinary};
  argv.insert(argv.end(), args.begin(), args.end());
  return efgsim::test::wait(efgsim::test::start(argv, log, limitKiB));
}

}  // namespace

// An output that cannot be created or written is found before anything is simulated.
TEST(OutputFaults, UnwritableOutputIsRefusedBeforeSimulating) {
  const fs::path dir = freshDir("unwritable");
  fs::create_directories(dir);
  const fs::path file = dir / "a-file";
  std::ofstream(file) << "in the way\n";
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases{
      {{"run", scene("cantilever.toml"), "--out", "/proc/self/efgsim-out"},
       "cannot create output directory"},
      {{"run", scene("flying_spaghetti.toml"), "--out", "/proc/self"}, "is not writable"},
      {{"run", scene("flying_spaghetti.toml"), "--out", (file / "sub").string()},
       "cannot create output directory"},
      {{"render", scene("flying_spaghetti.toml"), "--png", "-o", (file / "frames").string()},
       "cannot create output directory"},
      {{"render", scene("flying_spaghetti.toml"), "-o", "/proc/self/movie.mp4"}, "is not writable"},
  };
  for (const auto& c : cases) {
    const Ended e = run(c.args, dir / "log");
    EXPECT_TRUE(e.exited && e.status == 1) << e.output;
    EXPECT_TRUE(has(e.output, c.says)) << e.output;
    EXPECT_FALSE(has(e.output, "steps")) << "simulated before checking the output:\n" << e.output;
  }
  EXPECT_EQ(filesIn(dir), (std::vector<std::string>{"a-file", "log"}));
  fs::remove_all(dir);
}

// ulimit -f: the history stops growing at the limit. The run stops with status 1 and says
// so; history.csv holds the complete rows written before, and summary.json says what happened.
TEST(OutputFaults, FileSizeLimitKeepsTheCompleteHistoryRows) {
  const fs::path dir = freshDir("ulimit"), out = dir / "out";
  fs::create_directories(dir);
  const Ended e =
      run({"run", scene("flying_spaghetti.toml"), "--out", out.string()}, dir / "log", 100);
  EXPECT_TRUE(e.exited && e.status == 1) << e.output << " signal " << e.signal;
  EXPECT_TRUE(has(e.output, "File too large")) << e.output;
  EXPECT_TRUE(has(e.output, "complete rows up to t =")) << e.output;
  EXPECT_TRUE(leftovers(out).empty()) << leftovers(out).front();
  const History h = readHistory(out / "history.csv");
  EXPECT_EQ(h.problem, "");
  ASSERT_GT(h.t.size(), 10u);
  EXPECT_LT(h.t.back(), 15.0);  // the whole run would reach t = 15
  EXPECT_LE(fs::file_size(out / "history.csv"), 100u * 1024u);
  const auto j = readJson(out / "summary.json");
  EXPECT_EQ(j["status"], "output_failed");
  EXPECT_EQ(j["history_rows"].get<std::size_t>(), h.t.size());
  EXPECT_TRUE(has(j["history_error"].get<std::string>(), "File too large"));
  fs::remove_all(dir);
}

// A full disk: writes fail with ENOSPC, for the history and then perhaps for summary.json too.
namespace {

void fullDiskCase(const fs::path& dir) {
  SmallTmpfs disk(dir / "disk", "64k");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const fs::path out = disk.dir / "out";
  const Ended e = run({"run", scene("flying_spaghetti.toml"), "--out", out.string()}, dir / "log");
  EXPECT_TRUE(e.exited && e.status == 1) << e.output << " signal " << e.signal;
  EXPECT_TRUE(has(e.output, "No space left on device")) << e.output;
  EXPECT_TRUE(has(e.output, "complete rows up to t =")) << e.output;
  EXPECT_TRUE(leftovers(out).empty()) << leftovers(out).front();
  const History h = readHistory(out / "history.csv");
  EXPECT_EQ(h.problem, "");
  EXPECT_GT(h.t.size(), 10u);
  EXPECT_LT(h.t.back(), 15.0);
  if (fs::exists(out / "summary.json")) {  // it may fit in what the cut row freed
    const auto j = readJson(out / "summary.json");
    EXPECT_EQ(j["status"], "output_failed");
    EXPECT_EQ(j["history_rows"].get<std::size_t>(), h.t.size());
  } else {
    EXPECT_TRUE(has(e.output, "summary.json")) << e.output;
  }
}

}  // namespace

TEST(OutputFaults, FullDiskKeepsTheCompleteHistoryRows) {
  const fs::path dir = freshDir("full");
  fullDiskCase(dir);  // unmounts the tmpfs before the directory goes
  fs::remove_all(dir);
}

// A file-size limit on frames: the first PNG (or the movie) cannot be completed. Nothing is
// left under a final name and the message says why.
TEST(OutputFaults, RenderUnderAFileSizeLimitLeavesNoPartialFrameOrMovie) {
  const fs::path dir = freshDir("renderlimit"), frames = dir / "frames", movie = dir / "m.mp4";
  fs::create_directories(dir);
  Ended e = run({"render", scene("flying_spaghetti.toml"), "--set", "solver.t_end=1", "--fps", "10",
                 "--size", "320x180", "--png", "-o", frames.string()},
                dir / "log", 1);
  EXPECT_TRUE(e.exited && e.status == 1) << e.output << " signal " << e.signal;
  EXPECT_TRUE(has(e.output, "File too large")) << e.output;
  EXPECT_TRUE(filesIn(frames).empty()) << filesIn(frames).front();
  e = run({"render", scene("flying_spaghetti.toml"), "--set", "solver.t_end=3", "--size", "640x360",
           "-o", movie.string()},
          dir / "log", 16);
  EXPECT_TRUE(e.exited && e.status == 1) << e.output << " signal " << e.signal;
  EXPECT_TRUE(has(e.output, "ffmpeg")) << e.output;
  EXPECT_EQ(filesIn(dir), (std::vector<std::string>{"frames", "log"}));
  fs::remove_all(dir);
}

// ffmpeg killed while it encodes: status 1, ffmpeg named, no movie and no partial file.
TEST(OutputFaults, FfmpegKilledMidMovieLeavesNoMovie) {
  const fs::path dir = freshDir("ffkill"), movie = dir / "m.mp4";
  fs::create_directories(dir);
  const Child c = efgsim::test::start({kBinary, "render", scene("flying_spaghetti.toml"), "--size",
                                       "640x360", "-o", movie.string()},
                                      dir / "log");
  pid_t ffmpeg = -1;
  // Wait until ffmpeg has written part of the movie, then kill it.
  const bool started = efgsim::test::waitFor(c, [&] {
    ffmpeg = efgsim::test::childNamed(c.pid, "ffmpeg");
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(dir, ec))
      if (f.path().filename().string().rfind(".m.mp4.partial.mp4-", 0) == 0)
        return ffmpeg > 0 && fs::file_size(f.path(), ec) > 0 && !ec;
    return false;
  });
  ASSERT_TRUE(started) << "ffmpeg never started writing";
  ::kill(ffmpeg, SIGKILL);
  const Ended e = efgsim::test::wait(c);
  EXPECT_TRUE(e.exited && e.status == 1) << e.output << " signal " << e.signal;
  EXPECT_TRUE(has(e.output, "ffmpeg")) << e.output;
  EXPECT_EQ(filesIn(dir), (std::vector<std::string>{"log"}));
  fs::remove_all(dir);
}

namespace {

// What an interrupted `efgsim run` may leave: nothing, or a readable history.csv together with
// a summary.json that says "interrupted" and counts its rows; never a temporary.
void expectCleanInterruptedRun(const Ended& e, const fs::path& out) {
  if (e.exited) {
    EXPECT_EQ(e.status, 130) << e.output;
    EXPECT_TRUE(has(e.output, "interrupted")) << e.output;
  } else {
    // Only before main() installed its handler: then nothing at all may exist yet.
    EXPECT_EQ(e.signal, SIGINT) << e.output;
    EXPECT_FALSE(fs::exists(out)) << e.output;
  }
  EXPECT_TRUE(leftovers(out).empty()) << leftovers(out).front();
  EXPECT_EQ(fs::exists(out / "history.csv"), fs::exists(out / "summary.json"));
  if (!fs::exists(out / "history.csv")) return;
  const History h = readHistory(out / "history.csv");
  EXPECT_EQ(h.problem, "");
  const auto j = readJson(out / "summary.json");
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_EQ(j["history_rows"].get<std::size_t>(), h.t.size());
  EXPECT_DOUBLE_EQ(j["t_end"].get<double>(), h.t.back());  // the history ends where the run stopped
}

}  // namespace

// Ctrl-C while the run integrates (the history's temporary exists): status 130, and the rows
// up to the stop are kept.
TEST(OutputFaults, InterruptDuringTheRunKeepsTheHistory) {
  const fs::path dir = freshDir("intrun"), out = dir / "out";
  fs::create_directories(dir);
  const Child c = efgsim::test::start({kBinary, "run", scene("flying_spaghetti.toml"), "--set",
                                       "solver.t_end=1000", "--out", out.string()},
                                      dir / "log");
  ASSERT_TRUE(efgsim::test::waitFor(c, [&] { return !leftovers(out).empty(); }));
  ::kill(c.pid, SIGINT);
  const Ended e = efgsim::test::wait(c);
  ASSERT_TRUE(e.exited) << "signal " << e.signal;
  expectCleanInterruptedRun(e, out);
  EXPECT_TRUE(fs::exists(out / "history.csv")) << e.output;
  fs::remove_all(dir);
}

// Ctrl-C at a spread of moments from the start: before the scene is read, while the model is
// built, while it integrates. Whatever the moment, the invariants hold (the moments only
// spread the cases; no assertion depends on when the signal arrived).
TEST(OutputFaults, InterruptAtAnyMomentLeavesCompleteFilesOrNone) {
  const fs::path dir = freshDir("intany");
  fs::create_directories(dir);
  for (int us : {0, 1000, 3000, 10000, 30000, 100000, 300000}) {
    const fs::path out = dir / ("out" + std::to_string(us));
    const Child c = efgsim::test::start({kBinary, "run", scene("translational_joint.toml"), "--set",
                                         "solver.t_end=1000", "--out", out.string()},
                                        dir / "log");
    ::usleep(static_cast<useconds_t>(us));
    ::kill(c.pid, SIGINT);
    expectCleanInterruptedRun(efgsim::test::wait(c), out);
  }
  fs::remove_all(dir);
}

// Ctrl-C while PNG frames are written: status 130, and every frame on disk is a whole PNG
// (efgsim compare decodes each one; it never looks at the pixels here).
TEST(OutputFaults, InterruptDuringPngFramesKeepsWholeFrames) {
  const fs::path dir = freshDir("intpng"), frames = dir / "frames";
  fs::create_directories(dir);
  const Child c = efgsim::test::start({kBinary, "render", scene("flying_spaghetti.toml"), "--size",
                                       "320x180", "--png", "-o", frames.string()},
                                      dir / "log");
  ASSERT_TRUE(efgsim::test::waitFor(c, [&] { return fs::exists(frames / "frame_000002.png"); }));
  ::kill(c.pid, SIGINT);
  const Ended e = efgsim::test::wait(c);
  EXPECT_TRUE(e.exited && e.status == 130) << e.output << " signal " << e.signal;
  EXPECT_TRUE(has(e.output, "interrupted")) << e.output;
  EXPECT_TRUE(leftovers(frames).empty()) << leftovers(frames).front();
  const std::size_t n = filesIn(frames).size();
  EXPECT_GE(n, 3u);
  EXPECT_LT(n, 451u) << "the whole movie is 451 frames";
  const Ended cmp = run({"compare", frames.string(), frames.string()}, dir / "cmp.log");
  EXPECT_TRUE(cmp.exited && cmp.status == 0) << cmp.output;
  fs::remove_all(dir);
}

namespace {

// What a SIGKILL'ed `efgsim run` may leave under final names: nothing incomplete. No handler
// runs, so its temporaries stay (dot files beside the outputs, docs/reliability.md), but a
// history.csv is complete rows and a summary.json whole JSON that counts them.
void expectNothingIncomplete(const Ended& e, const fs::path& out) {
  EXPECT_TRUE((!e.exited && e.signal == SIGKILL) || (e.exited && e.status == 0))
      << e.output << " signal " << e.signal;
  for (const std::string& name : filesIn(out)) {
    if (name[0] == '.') continue;  // a temporary: never read as a result
    if (name == "history.csv") {
      EXPECT_EQ(readHistory(out / name).problem, "") << out;
    } else {
      ASSERT_EQ(name, "summary.json") << out;
      nlohmann::json j;
      ASSERT_NO_THROW(j = readJson(out / name)) << out;
      ASSERT_TRUE(fs::exists(out / "history.csv")) << out;
      EXPECT_EQ(j["history_rows"].get<std::size_t>(), readHistory(out / "history.csv").t.size());
    }
  }
  if (e.exited) {
    EXPECT_TRUE(leftovers(out).empty()) << leftovers(out).front();
  }
}

}  // namespace

// SIGKILL at a spread of moments: while a long run integrates (0 to 300 ms), and across the
// end of a short one (0 to 76 ms: its integration, the renames of its outputs, after it).
// Whatever the moment, nothing under a final name is incomplete (the moments only spread the
// cases; no assertion depends on when the signal arrived).
TEST(OutputFaults, KillAtAnyMomentLeavesNoIncompleteFileUnderAFinalName) {
  const fs::path dir = freshDir("kill");
  fs::create_directories(dir);
  struct Case {
    const char* tEnd;
    std::vector<int> us;
  } cases[] = {{"solver.t_end=1000", {0, 1000, 3000, 10000, 30000, 100000, 300000}},
               {"solver.t_end=0.5", {}}};
  for (int us = 0; us <= 76000; us += 4000) cases[1].us.push_back(us);
  int n = 0;
  for (const Case& c : cases)
    for (int us : c.us) {
      const fs::path out = dir / ("out" + std::to_string(n++));
      const Child child = efgsim::test::start({kBinary, "run", scene("translational_joint.toml"),
                                               "--set", c.tEnd, "--out", out.string()},
                                              dir / "log");
      ::usleep(static_cast<useconds_t>(us));
      ::kill(child.pid, SIGKILL);
      expectNothingIncomplete(efgsim::test::wait(child), out);
    }
  fs::remove_all(dir);
}

// SIGKILL while PNG frames are written: every frame under its final name is a whole PNG.
TEST(OutputFaults, KillDuringPngFramesLeavesOnlyWholeFrames) {
  const fs::path dir = freshDir("killpng"), frames = dir / "frames";
  fs::create_directories(dir);
  const Child c = efgsim::test::start({kBinary, "render", scene("flying_spaghetti.toml"), "--size",
                                       "320x180", "--png", "-o", frames.string()},
                                      dir / "log");
  const bool framesWritten =
      efgsim::test::waitFor(c, [&] { return fs::exists(frames / "frame_000002.png"); });
  ::kill(c.pid, SIGKILL);
  const Ended e = efgsim::test::wait(c);
  ASSERT_TRUE(framesWritten) << e.output;
  EXPECT_TRUE(!e.exited && e.signal == SIGKILL) << e.output;
  for (const auto& f : leftovers(frames)) fs::remove(frames / f);  // temporaries: not frames
  EXPECT_GE(filesIn(frames).size(), 3u);
  const Ended cmp = run({"compare", frames.string(), frames.string()}, dir / "cmp.log");
  EXPECT_TRUE(cmp.exited && cmp.status == 0) << cmp.output;
  fs::remove_all(dir);
}
