// `efgsim render -o NAME`: the format by NAME's extension (MP4, WebM, GIF; PNG frames in a
// directory), what is refused before simulating, and frames at their exact times. Short runs
// at small sizes: the suite runs again under ASan. ffprobe is started with an argument vector.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <unistd.h>

#include "engine/simulator.hpp"
#include "tests/child_process.hpp"
#include "tests/test_support.hpp"
#include "tools/common/frame_capture.hpp"
#include "tools/scene/scene_loader.hpp"

namespace fs = std::filesystem;
using efgsim::test::Ended;

namespace {

fs::path freshDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("efgsim-formats-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Runs argv (argv[0] the program) with its output in dir/log.
Ended run(const std::vector<std::string>& argv, const fs::path& dir) {
  return efgsim::test::wait(efgsim::test::start(argv, dir / "log"));
}

// efgsim render of the translational joint over 0.2 s at 20 fps (frames at t = 0, 0.05, ..,
// 0.2) at 160x96, into `out`; `before` goes in front of efgsim (/usr/bin/env PATH=...).
Ended render(const fs::path& out, const fs::path& dir, std::vector<std::string> before = {}) {
  before.insert(
      before.end(),
      {EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
       "solver.t_end=0.2", "--fps", "20", "--size", "160x96", "-o", out.string()});
  return run(before, dir);
}

std::vector<std::string> filesIn(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

struct Format {
  const char* extension;
  const char* formatName;  // ffprobe's format_name
  const char* codec;       // ffprobe's codec_name
};

class RenderFormats : public testing::TestWithParam<Format> {};

}  // namespace

// Each extension gets its container and codec, with every frame (t = 0 .. 0.2 at 20 fps: 5)
// at the requested size; nothing else is left beside the movie.
TEST_P(RenderFormats, ExtensionDecidesContainerCodecFramesAndSize) {
  const Format f = GetParam();
  const fs::path dir = freshDir(f.extension + 1), movie = dir / (std::string("m") + f.extension);
  const Ended e = render(movie, dir);
  ASSERT_TRUE(e.exited && e.status == 0) << e.output;
  const Ended p =
      run({"/usr/bin/ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames",
           "-show_entries", "format=format_name:stream=codec_name,width,height,nb_read_frames",
           "-of", "default=noprint_wrappers=1", movie.string()},
          dir);
  ASSERT_TRUE(p.exited && p.status == 0) << p.output;
  EXPECT_NE(p.output.find(std::string("codec_name=") + f.codec + "\n"), std::string::npos)
      << p.output;
  EXPECT_NE(p.output.find("width=160\nheight=96\n"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find("nb_read_frames=5\n"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find(std::string("format_name=") + f.formatName + "\n"), std::string::npos)
      << p.output;
  EXPECT_EQ(filesIn(dir), (std::vector<std::string>{"log", movie.filename().string()}));
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Movies, RenderFormats,
                         testing::Values(Format{".mp4", "mov,mp4,m4a,3gp,3g2,mj2", "h264"},
                                         Format{".webm", "matroska,webm", "vp9"},
                                         Format{".gif", "gif", "gif"}),
                         [](const auto& p) { return std::string(p.param.extension + 1); });

// An extension efgsim does not write is refused before anything is simulated or created:
// exit 2, the option and its value named, what is written listed (before, each was a
// directory of PNG frames, after 20 s of simulated motion).
TEST(RenderFormatsRefusal, ExtensionNotWrittenIsRefusedBeforeSimulating) {
  const fs::path dir = freshDir("refused");
  for (const std::string name : {"m.avi", "m.mkv", "m.png", "sub/m.MOV"}) {
    const Ended e =
        run({EFGSIM_BINARY, "render", efgsim::test::scenepath("translational_joint.toml"), "--set",
             "solver.t_end=20", "--fps", "1", "-o", (dir / name).string()},
            dir);
    EXPECT_TRUE(e.exited && e.status == 2) << name << ": " << e.output;
    EXPECT_NE(e.output.find("-o " + (dir / name).string() + ": efgsim does not write"),
              std::string::npos)
        << e.output;
    EXPECT_NE(e.output.find(".mp4 (H.264), .webm (VP9), .gif, or a directory of PNG frames"),
              std::string::npos)
        << e.output;
    EXPECT_EQ(filesIn(dir), std::vector<std::string>{"log"}) << name;
  }
  fs::remove_all(dir);
}

// An ffmpeg without the format's encoder (asked once: ffmpeg -encoders) is refused before
// simulating, naming the encoder; a format whose encoder it has is written.
TEST(RenderFormatsRefusal, FfmpegWithoutTheEncoderIsRefusedNamingIt) {
  const fs::path dir = freshDir("encoder"), bin = dir / "bin";
  fs::create_directories(bin);
  {
    // An ffmpeg that lists libx264 only; any other use runs the real one.
    std::ofstream script(bin / "ffmpeg");
    script << "#!/bin/sh\nif [ \"$3\" = -encoders ]; then\n"
              "  printf ' V....D libx264   H.264\\n V..... png   PNG\\n'; exit 0\nfi\n"
              "exec /usr/bin/ffmpeg \"$@\"\n";
  }
  fs::permissions(bin / "ffmpeg", fs::perms::owner_all);
  const std::vector<std::string> env{"/usr/bin/env", "PATH=" + bin.string() + ":/usr/bin:/bin"};
  for (const auto& [name, encoder] :
       {std::pair{"m.webm", "libvpx-vp9"}, std::pair{"m.gif", "gif"}}) {
    const Ended e = render(dir / name, dir, env);
    EXPECT_TRUE(e.exited && e.status == 2) << e.output;
    EXPECT_NE(e.output.find(std::string("has no ") + encoder + " encoder"), std::string::npos)
        << e.output;
    EXPECT_EQ(filesIn(dir), (std::vector<std::string>{"bin", "log"}));
  }
  const Ended ok = render(dir / "m.mp4", dir, env);
  EXPECT_TRUE(ok.exited && ok.status == 0) << ok.output;
  EXPECT_TRUE(fs::is_regular_file(dir / "m.mp4"));
  fs::remove_all(dir);
}

namespace {

// Frame k of a render at fps and speed: the frames captured at t = k / (fps * speed).
void expectFramesAtTheirTimes(const std::string& integrator) {
  const efgsim::Scene scene =
      efgsim::loadScene(efgsim::test::scenepath("translational_joint.toml"),
                        {"solver.t_end=0.25", "solver.integrator=" + integrator});
  const efgsim::Model model = efgsim::buildModel(scene);
  const auto dyn = std::make_shared<const efgsim::Dynamics>(efgsim::Dynamics::build(model));
  efgsim::Simulator sim(dyn, model.solver);
  efgsim::State s = dyn->initialState();
  const double fps = 30.0, speed = 1.3;
  std::vector<double> times;
  for (int k = 0; k / (fps * speed) <= 0.25; ++k) times.push_back(k / (fps * speed));
  const efgsim::Captured c = efgsim::captureFrames(*dyn, sim, s, times);
  ASSERT_TRUE(c.ok) << sim.failure().message;
  ASSERT_EQ(c.frames.size(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_DOUBLE_EQ(c.frames[k].data.t, times[k]) << "frame " << k;  // the overlay's time
    EXPECT_DOUBLE_EQ(c.frames[k].snap.t, times[k]) << "frame " << k;  // the drawing's
  }
}

}  // namespace

// The steps land on every frame time (dt = 1e-3 does not divide 1/39): frame k shows, and its
// overlay says, t = k / (fps * speed), with the constant step and with the adaptive pair.
TEST(RenderFormatsFrameTimes, FrameRequestedAtTShowsTimeT) {
  expectFramesAtTheirTimes("rk4");
  expectFramesAtTheirTimes("dopri5");
}

// An adaptive step cut at a landing time T ends on T exactly, also where t0 + (T - t0) rounds
// past T (T > 2 t0: the difference is not exact). Before, that landing was never visited and
// its frame was missing (taken at the step after it).
TEST(RenderFormatsFrameTimes, AdaptiveStepCutAtALandingTimeEndsOnIt) {
  const efgsim::Scene scene = efgsim::loadScene(efgsim::test::scenepath("translational_joint.toml"),
                                                {"solver.integrator=dopri5", "solver.dt=1e-6"});
  const efgsim::Model model = efgsim::buildModel(scene);
  const auto dyn = std::make_shared<const efgsim::Dynamics>(efgsim::Dynamics::build(model));
  efgsim::Simulator sim(dyn, model.solver);
  efgsim::State s = dyn->initialState();
  ASSERT_TRUE(sim.advance(s));  // h = 1e-6, far below the error allowed: the next is 5x
  const double t0 = s.t;
  double T = 0.0;
  for (double r = 2.1; r < 4.0 && T == 0.0; r += 1e-3)  // within the next step, 5 t0
    if (t0 + (r * t0 - t0) != r * t0) T = r * t0;
  ASSERT_GT(T, 0.0) << "no landing time whose difference rounds";
  std::vector<double> seen;
  sim.setLandingTimes({T}, [&](std::size_t, const efgsim::State& at) { seen.push_back(at.t); });
  ASSERT_TRUE(sim.advance(s));
  EXPECT_EQ(s.t, T);
  EXPECT_EQ(seen, std::vector<double>{T});
}

// Every dynamic scene in scenes/ (the new ones too, without listing them here) renders to an
// MP4 that ffprobe decodes with every frame: t = 0 .. 0.1 at 20 fps, 3 frames.
TEST(SceneMovies, EveryDynamicSceneRendersToAPlayableMp4) {
  const fs::path dir = freshDir("scenes");
  int rendered = 0;
  for (const auto& e : fs::directory_iterator(fs::path(EFGSIM_SOURCE_DIR) / "scenes")) {
    if (e.path().extension() != ".toml") continue;
    if (efgsim::loadScene(e.path().string()).spec.solver.kind != efgsim::SolverKind::Dynamic)
      continue;
    const fs::path movie = dir / (e.path().stem().string() + ".mp4");
    const Ended r = run({EFGSIM_BINARY, "render", e.path().string(), "--set", "solver.t_end=0.1",
                         "--fps", "20", "--size", "96x64", "-o", movie.string()},
                        dir);
    ASSERT_TRUE(r.exited && r.status == 0) << e.path() << ": " << r.output;
    const Ended p = run({"/usr/bin/ffprobe", "-v", "error", "-select_streams", "v:0",
                         "-count_frames", "-show_entries", "stream=codec_name,nb_read_frames",
                         "-of", "default=noprint_wrappers=1", movie.string()},
                        dir);
    ASSERT_TRUE(p.exited && p.status == 0) << p.output;
    EXPECT_NE(p.output.find("codec_name=h264\nnb_read_frames=3\n"), std::string::npos)
        << e.path() << ": " << p.output;
    ++rendered;
  }
  EXPECT_GE(rendered, 4);  // the paper's two, the four-bar and the slider-crank at least
}
