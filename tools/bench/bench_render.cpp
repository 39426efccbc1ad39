// Benchmark of the rendering pipeline (not a test): at 1280x720, on the translational joint's
// frames, all figures in one run:
//   breakdown  where a drawn frame's time goes: clear, scene, overlay, read back, each stage
//              ended by glFinish (GL is asynchronous: without it a stage's work is counted in
//              the next one that waits), and the same frames drawn without the glFinishes,
//   draw       drawing a frame and reading it back, frames/s,
//   mp4, webm, gif  the whole pipeline into a movie (draw; ffmpeg fed by a worker thread),
//   png        the whole pipeline into PNG files (draw; libpng on a worker),
//   ffmpeg alone    each movie format's ffmpeg encoding the same raw frames from memory,
//              run in pairs with its pipeline (alone, pipeline, alone, ...; --pairs, 3): the
//              medians of each and of the pairs' shares, so that both see the same machine,
//   landing    the simulation with the steps landing on the frame times (efgsim render's
//              frames, tools/common/frame_capture) against the first step at or after each.
//   ./build/tools/efgsim_bench_render [frames] [--gl auto|egl|osmesa] [--pairs N]
//   (frames 1..100000, default 90; pairs 1..99, default 3)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <string>
#include <vector>

#include "engine/simulator.hpp"
#include "engine/snapshot.hpp"
#include "render/gl_context.hpp"
#include "render/async_writer.hpp"
#include "render/gl_api.hpp"
#include "render/image_output.hpp"
#include "render/movie_format.hpp"
#include "render/offscreen_gl.hpp"
#include "render/overlay.hpp"
#include "render/scene_drawer.hpp"
#include "tools/common/exit_status.hpp"
#include "tools/common/frame_capture.hpp"
#include "tools/common/overlay_data.hpp"
#include "tools/scene/scene_loader.hpp"
#include "tools/common/messages.hpp"

using namespace efgsim;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int W = 1280, H = 720;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Frames per second of n frames since t0.
double rate(Clock::time_point t0, int n) {
  return n / seconds(t0, Clock::now());
}

// The frames drawn: a snapshot and the overlay's data at each frame time.
struct Frames {
  std::vector<Snapshot> snaps;
  std::vector<render::OverlayData> data;
};

// count frame times evenly over [0, t_end] (one frame: t = 0).
std::vector<double> frameTimes(double tEnd, int count) {
  std::vector<double> times;
  for (int k = 0; k < count; ++k)
    times.push_back(count == 1 ? 0.0 : std::min(tEnd, tEnd * k / (count - 1)));
  return times;
}

struct Simulated {
  Frames frames;
  double nearest = 0, landed = 0, stepsOnly = 0;  // wall times [s]
  long nearestSteps = 0, landedSteps = 0;
};

// The translational joint's run three ways: steps only; a frame at the first step at or after
// each frame time (the frames drawn below); the steps landing on the frame times.
bool simulateFrames(int count, Simulated& r) {
  const Scene scene =
      loadScene(std::string(EFGSIM_SOURCE_DIR) + "/scenes/translational_joint.toml");
  const Model model = buildModel(scene);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(model));
  const Dynamics& dyn = *dynamics;
  const std::vector<double> times = frameTimes(model.solver.tEnd, count);
  {
    Simulator sim(dynamics, model.solver);
    State s = dyn.initialState();
    const auto t0 = Clock::now();
    while (!sim.finished(s))
      if (!sim.advance(s)) return false;
    r.stepsOnly = seconds(t0, Clock::now());
  }
  {
    Simulator sim(dynamics, model.solver);
    State s = dyn.initialState();
    OverlayTrack track;
    Frames& f = r.frames;
    const auto t0 = Clock::now();
    while (static_cast<int>(f.snaps.size()) < count) {
      if (s.t >= times[f.snaps.size()] - 1e-12 || sim.finished(s)) {
        f.snaps.push_back(makeSnapshot(dyn, s, 240));
        track.sample(dyn, s, true);
        f.data.push_back(overlayData(dyn, s, track));
        continue;
      }
      if (!sim.advance(s)) return false;
      track.sample(dyn, s);
      ++r.nearestSteps;
    }
    r.nearest = seconds(t0, Clock::now());
  }
  Simulator sim(dynamics, model.solver);
  State s = dyn.initialState();
  const auto t0 = Clock::now();
  const Captured c = captureFrames(dyn, sim, s, times, [&](double) { ++r.landedSteps; });
  r.landed = seconds(t0, Clock::now());
  return c.ok && c.frames.size() == times.size();
}

// The GL context, painter and overlay at W x H; draw(k) draws frame k and reads it into rgba.
struct Drawer {
  Drawer(const Frames& f, render::GlBackend b) : frames(f), gl(W, H, b) {}
  const Frames& frames;
  render::OffscreenGl gl;
  render::Painter painter;
  render::Overlay overlay{W, H, 30.0f};
  const render::View view =
      render::View::frame({-5, -1}, {21, 6}, W, H, 0.06, static_cast<int>(0.4 * H));
  std::vector<std::uint8_t> rgba;

  std::size_t size() const { return frames.snaps.size(); }
  void draw(std::size_t k) {
    gl.begin(1, 1, 1);
    render::drawSnapshot(painter, frames.snaps[k], view, {});
    painter.flush(W, H);
    overlay.draw(frames.data[k], true);
    gl.read(rgba);  // glReadPixels waits for the frame: the frame's work is done here
  }
};

// Where a frame's time goes [ms per frame]: each stage ended by glFinish, so that llvmpipe's
// rasterising of a stage is counted in that stage; they add up to `total`, that loop's frame
// time. `plain` is the same frames drawn without the glFinishes (Drawer::draw).
struct Breakdown {
  double clear = 0, scene = 0, overlay = 0, read = 0, total = 0, plain = 0;
};

Breakdown profileFrames(Drawer& d, int passes) {
  Breakdown b;
  const auto n = static_cast<double>(passes) * static_cast<double>(d.size());
  for (int p = 0; p < passes; ++p) {
    const auto start = Clock::now();
    for (std::size_t k = 0; k < d.size(); ++k) {
      const auto t0 = Clock::now();
      d.gl.begin(1, 1, 1);
      glFinish();
      const auto t1 = Clock::now();
      render::drawSnapshot(d.painter, d.frames.snaps[k], d.view, {});
      d.painter.flush(W, H);
      glFinish();
      const auto t2 = Clock::now();
      d.overlay.draw(d.frames.data[k], true);
      glFinish();
      const auto t3 = Clock::now();
      d.gl.read(d.rgba);
      const auto t4 = Clock::now();
      b.clear += seconds(t0, t1);
      b.scene += seconds(t1, t2);
      b.overlay += seconds(t2, t3);
      b.read += seconds(t3, t4);
    }
    b.total += seconds(start, Clock::now());
    const auto plain = Clock::now();
    for (std::size_t k = 0; k < d.size(); ++k) d.draw(k);
    b.plain += seconds(plain, Clock::now());
  }
  for (double* x : {&b.clear, &b.scene, &b.overlay, &b.read, &b.total, &b.plain}) *x *= 1e3 / n;
  return b;
}

// ffmpeg alone on the first `count` of the drawn frames, from memory, through the same writer
// thread as the pipeline.
double ffmpegAlone(const std::vector<std::vector<std::uint8_t>>& raw, std::size_t count,
                   const fs::path& dir, render::MovieFormat format) {
  const std::string name = std::string("alone") + render::movieFormatInfo(format).extension;
  const auto t0 = Clock::now();
  {
    render::MovieWriter movie(dir / name, W, H, 30.0, format);
    render::AsyncWriter writer([&](const render::AsyncWriter::Frame& f, long) { movie.write(f); });
    std::vector<std::uint8_t> frame;
    for (std::size_t k = 0; k < count; ++k) {
      frame = raw[k];  // (the frames differ, as in the pipeline)
      writer.push(frame);
    }
    writer.finish();
    movie.finish();
  }
  return rate(t0, static_cast<int>(count));
}

// The whole pipeline into a movie: draw, then ffmpeg on a worker's pipe.
double moviePipeline(Drawer& d, const fs::path& dir, render::MovieFormat format) {
  const auto t0 = Clock::now();
  {
    const std::string name = std::string("pipeline") + render::movieFormatInfo(format).extension;
    render::MovieWriter movie(dir / name, W, H, 30.0, format);
    render::AsyncWriter writer([&](const render::AsyncWriter::Frame& f, long) { movie.write(f); });
    for (std::size_t k = 0; k < d.size(); ++k) {
      d.draw(k);
      writer.push(d.rgba);
    }
    writer.finish();
    movie.finish();
  }
  return rate(t0, static_cast<int>(d.size()));
}

// The whole pipeline into PNG files: draw, libpng on a worker.
double pngPipeline(Drawer& d, const fs::path& dir) {
  const auto t0 = Clock::now();
  {
    render::AsyncWriter writer([&](const render::AsyncWriter::Frame& f, long k) {
      render::writePng(dir / fmt::format("frame_{:06d}.png", k), W, H, f);
    });
    for (std::size_t k = 0; k < d.size(); ++k) {
      d.draw(k);
      writer.push(d.rgba);
    }
    writer.finish();
  }
  return rate(t0, static_cast<int>(d.size()));
}

struct Args {
  int frames = 90;
  int pairs = 3;
  render::GlBackend gl = render::GlBackend::Auto;
};

// A movie format's figures: the medians of its runs alone and in the pipeline, and of the
// pairs' shares (pipeline / alone), with their range.
struct MovieFigures {
  double alone = 0.0, pipeline = 0.0, share = 0.0, shareMin = 0.0, shareMax = 0.0;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// After a short warm-up of ffmpeg alone (its start-up and the page cache would otherwise
// count against the first run), `pairs` runs alone and in the pipeline, interleaved.
MovieFigures measureMovie(Drawer& d, const std::vector<std::vector<std::uint8_t>>& raw,
                          const fs::path& dir, render::MovieFormat format, int pairs) {
  ffmpegAlone(raw, std::min<std::size_t>(10, raw.size()), dir, format);
  std::vector<double> alone, pipeline, share;
  for (int i = 0; i < pairs; ++i) {
    alone.push_back(ffmpegAlone(raw, raw.size(), dir, format));
    pipeline.push_back(moviePipeline(d, dir, format));
    share.push_back(pipeline.back() / alone.back());
  }
  MovieFigures m;
  m.alone = median(alone);
  m.pipeline = median(pipeline);
  m.share = median(share);
  m.shareMin = *std::min_element(share.begin(), share.end());
  m.shareMax = *std::max_element(share.begin(), share.end());
  return m;
}

// [frames] [--gl B]; false (with a message) for anything else.
bool parseArgs(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--gl" && i + 1 < argc) {
      const auto b = render::parseGlBackend(argv[++i]);
      if (!b) {
        printError("efgsim_bench_render: --gl {}: auto, egl or osmesa\n", argv[i]);
        return false;
      }
      a.gl = *b;
      continue;
    }
    if (arg == "--pairs" && i + 1 < argc) {
      char* end = nullptr;
      const long n = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || n < 1 || n > 99) {
        printError("efgsim_bench_render: --pairs {}: 1 to 99\n", argv[i]);
        return false;
      }
      a.pairs = static_cast<int>(n);
      continue;
    }
    char* end = nullptr;
    const long n = std::strtol(arg.c_str(), &end, 10);
    if (end == arg.c_str() || *end != '\0' || n < 1 || n > 100000) {
      printError(
          "efgsim_bench_render: {}: the number of frames, 1 to 100000 (default 90); "
          "usage: efgsim_bench_render [frames] [--gl auto|egl|osmesa] [--pairs N]\n",
          arg);
      return false;
    }
    a.frames = static_cast<int>(n);
  }
  return true;
}

void printFigures(const Args& a, const Drawer& d, const Simulated& sim, const Breakdown& b,
                  double drawRate, const MovieFigures movies[3], double pngRate) {
  fmt::print("frames {} at {}x{}, gl {}: {}\n", a.frames, W, H, d.gl.context().description(),
             d.gl.context().renderer());
  const char* lp = std::getenv("LP_NUM_THREADS");
  fmt::print("LP_NUM_THREADS {}\n",
             lp ? lp : "unset (llvmpipe: one thread per core)");  // 0 unless set
  fmt::print(
      "per frame, each stage ended by glFinish: clear {:.2f} ms + scene {:.2f} ms + overlay "
      "{:.2f} ms + read back {:.2f} ms = {:.2f} ms (that loop: {:.2f} ms a frame)\n",
      b.clear, b.scene, b.overlay, b.read, b.clear + b.scene + b.overlay + b.read, b.total);
  fmt::print("the same frames without the glFinishes: {:.2f} ms a frame\n", b.plain);
  fmt::print("draw+read only      {:7.1f} frames/s\n", drawRate);
  const char* what[3] = {"MP4 ", "WebM", "GIF "};
  const char* how[3] = {"libx264 veryfast, one thread", "libvpx-vp9 realtime, one thread",
                        "palettegen/paletteuse"};
  fmt::print("movies: medians of {} runs alone and {} in the pipeline, interleaved\n", a.pairs,
             a.pairs);
  for (int f = 0; f < 3; ++f)
    fmt::print("{} ffmpeg alone   {:7.1f} frames/s ({}, raw RGBA frames from memory)\n", what[f],
               movies[f].alone, how[f]);
  for (int f = 0; f < 3; ++f)
    fmt::print(
        "{} pipeline       {:7.1f} frames/s ({:.0f} % of its ffmpeg alone: the median of the "
        "pairs' shares, range {:.0f}-{:.0f} %{})\n",
        what[f], movies[f].pipeline, 100.0 * movies[f].share, 100.0 * movies[f].shareMin,
        100.0 * movies[f].shareMax, f == 0 ? "; target 90 %" : "");
  fmt::print("PNG  pipeline       {:7.1f} frames/s (libpng level 2 on a worker; target 60)\n",
             pngRate);
  fmt::print(
      "simulation: steps only {:.3f} s; frames at the first step at or after each time {:.3f} s "
      "({} steps); landing on the frame times {:.3f} s ({} steps)\n",
      sim.stepsOnly, sim.nearest, sim.nearestSteps, sim.landed, sim.landedSteps);
}

}  // namespace

int main(int argc, char** argv) {
  efgsim::render::preferInlineRasterizer();  // as efgsim does, before any thread
  Args a;
  if (!parseArgs(argc, argv, a)) return efgsim::kExitInput;
  Simulated sim;
  if (!simulateFrames(a.frames, sim)) return efgsim::kExitSolver;
  Drawer d(sim.frames, a.gl);
  const fs::path dir = fs::temp_directory_path() / "efgsim-bench-render";
  fs::create_directories(dir);
  for (std::size_t k = 0; k < d.size(); ++k) d.draw(k);  // warm-up: llvmpipe's shader variants
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < d.size(); ++k) d.draw(k);
  const double drawRate = rate(t0, a.frames);
  const Breakdown b = profileFrames(d, std::max(1, 90 / a.frames));
  const render::MovieFormat formats[3] = {render::MovieFormat::Mp4, render::MovieFormat::WebM,
                                          render::MovieFormat::Gif};
  std::vector<std::vector<std::uint8_t>> raw;
  for (std::size_t k = 0; k < d.size(); ++k) {
    d.draw(k);
    raw.push_back(d.rgba);
  }
  MovieFigures movies[3];
  for (int f = 0; f < 3; ++f) movies[f] = measureMovie(d, raw, dir, formats[f], a.pairs);
  const double pngRate = pngPipeline(d, dir);
  fs::remove_all(dir);
  printFigures(a, d, sim, b, drawRate, movies, pngRate);
  return efgsim::kExitDone;
}
