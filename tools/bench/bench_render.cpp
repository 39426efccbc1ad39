// Benchmark of the rendering pipeline (not a test): at 1280x720, frames per second of
//   draw      drawing a frame and reading it back (scene, overlay, 4x MSAA resolve),
//   mp4       the whole pipeline into an MP4 (draw, then ffmpeg on a worker's pipe),
//   webm, gif the same into a WebM (VP9) and a GIF (palettegen/paletteuse),
//   png       the whole pipeline into PNG files (draw, libpng on a worker),
//   ffmpeg    ffmpeg alone encoding the same raw frames from memory,
// all in one run on the translational joint's frames.
//   ./build/tools/efgsim_bench_render [frames]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>

#include "tools/common/exit_status.hpp"
#include "tools/common/overlay_data.hpp"
#include "engine/simulator.hpp"
#include "engine/snapshot.hpp"
#include "render/async_writer.hpp"
#include "render/gl_api.hpp"
#include "render/image_output.hpp"
#include "render/offscreen_gl.hpp"
#include "render/overlay.hpp"
#include "render/scene_drawer.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

void glFinishForBench() {
  glFinish();
}

constexpr int W = 1280, H = 720;

// Frames per second of n frames since t0.
double rate(Clock::time_point t0, int n) {
  return n / std::chrono::duration<double>(Clock::now() - t0).count();
}

// The frames drawn: a snapshot and the overlay's data at each frame time.
struct Frames {
  std::vector<Snapshot> snaps;
  std::vector<render::OverlayData> data;
};

// Simulates the translational joint scene and keeps `count` frames evenly over the run (the
// last repeated if the run ends early); false if a step fails.
bool simulateFrames(int count, Frames& f) {
  const Scene scene =
      loadScene(std::string(EFGSIM_SOURCE_DIR) + "/scenes/translational_joint.toml");
  const Model model = buildModel(scene);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(model));
  const Dynamics& dyn = *dynamics;
  Simulator sim(dynamics, model.solver);
  State s = dyn.initialState();
  OverlayTrack track;
  const double frameDt = model.solver.tEnd / (count - 1);
  while (static_cast<int>(f.snaps.size()) < count) {
    if (s.t >= static_cast<double>(f.snaps.size()) * frameDt - 1e-12) {
      f.snaps.push_back(makeSnapshot(dyn, s, 240));
      track.sample(dyn, s, true);
      f.data.push_back(overlayData(dyn, s, track));
    }
    if (!sim.finished(s) && !sim.advance(s)) return false;
    if (sim.finished(s) && static_cast<int>(f.snaps.size()) < count) {
      f.snaps.push_back(f.snaps.back());
      f.data.push_back(f.data.back());
    }
  }
  return true;
}

// The GL context, painter and overlay at W x H; draw(k) draws frame k and reads it into rgba.
struct Drawer {
  explicit Drawer(const Frames& f) : frames(f) {}
  const Frames& frames;
  render::OffscreenGl gl{W, H};
  render::Painter painter;
  render::Overlay overlay{W, H, 30.0f};
  const render::View view =
      render::View::frame({-5, -1}, {21, 6}, W, H, 0.06, static_cast<int>(0.4 * H));
  std::vector<std::uint8_t> rgba;

  void draw(int k) {
    gl.begin(1, 1, 1);
    render::drawSnapshot(painter, frames.snaps[k], view, {});
    painter.flush(W, H);
    overlay.draw(frames.data[k], true);
    gl.read(rgba);
  }
};

// Prints where a frame's time goes: clearing, the scene, the overlay, the read-back.
void profileFrame(Drawer& d, int count) {
  double tClear = 0, tScene = 0, tOverlay = 0, tRead = 0;
  for (int k = 0; k < count; ++k) {
    auto a = Clock::now();
    d.gl.begin(1, 1, 1);
    glFinishForBench();
    auto b = Clock::now();
    render::drawSnapshot(d.painter, d.frames.snaps[k], d.view, {});
    d.painter.flush(W, H);
    glFinishForBench();
    auto c = Clock::now();
    d.overlay.draw(d.frames.data[k], true);
    glFinishForBench();
    auto e0 = Clock::now();
    d.gl.read(d.rgba);
    auto e = Clock::now();
    tClear += std::chrono::duration<double>(b - a).count();
    tScene += std::chrono::duration<double>(c - b).count();
    tOverlay += std::chrono::duration<double>(e0 - c).count();
    tRead += std::chrono::duration<double>(e - e0).count();
  }
  fmt::print(
      "per frame: clear {:.1f} ms, scene {:.1f} ms, overlay {:.1f} ms, read back {:.1f} ms\n",
      1e3 * tClear / count, 1e3 * tScene / count, 1e3 * tOverlay / count, 1e3 * tRead / count);
}

// ffmpeg alone on the same frames, from memory: the best of two runs after a warm-up (its
// start-up and the page cache would otherwise count against it).
double ffmpegAlone(Drawer& d, int count, const fs::path& dir) {
  std::vector<std::vector<std::uint8_t>> raw;
  for (int k = 0; k < count; ++k) {
    d.draw(k);
    raw.push_back(d.rgba);
  }
  double ffmpegRate = 0.0;
  for (int run = 0; run < 3; ++run) {
    const auto t0 = Clock::now();
    {  // the same writer thread as the pipeline, fed from memory instead of drawing
      render::MovieWriter movie(dir / "alone.mp4", W, H, 30.0);
      render::AsyncWriter writer(
          [&](const render::AsyncWriter::Frame& f, long) { movie.write(f); });
      std::vector<std::uint8_t> frame;
      for (int k = 0; k < (run == 0 ? 10 : count); ++k) {
        frame = raw[k];  // (the frames differ, as in the pipeline)
        writer.push(frame);
      }
      writer.finish();
      movie.finish();
    }
    if (run > 0) ffmpegRate = std::max(ffmpegRate, rate(t0, count));
  }
  return ffmpegRate;
}

// The whole pipeline into a movie: draw, then ffmpeg on a worker's pipe.
double moviePipeline(Drawer& d, int count, const fs::path& dir, render::MovieFormat format) {
  const auto t0 = Clock::now();
  {
    const std::string name = std::string("pipeline") + render::movieFormatInfo(format).extension;
    render::MovieWriter movie(dir / name, W, H, 30.0, format);
    render::AsyncWriter writer([&](const render::AsyncWriter::Frame& f, long) { movie.write(f); });
    for (int k = 0; k < count; ++k) {
      d.draw(k);
      writer.push(d.rgba);
    }
    writer.finish();
    movie.finish();
  }
  return rate(t0, count);
}

// The whole pipeline into PNG files: draw, libpng on a worker.
double pngPipeline(Drawer& d, int count, const fs::path& dir) {
  const auto t0 = Clock::now();
  {
    render::AsyncWriter writer([&](const render::AsyncWriter::Frame& f, long k) {
      render::writePng(dir / fmt::format("frame_{:06d}.png", k), W, H, f);
    });
    for (int k = 0; k < count; ++k) {
      d.draw(k);
      writer.push(d.rgba);
    }
    writer.finish();
  }
  return rate(t0, count);
}

}  // namespace

int main(int argc, char** argv) {
  const int count = argc > 1 ? std::atoi(argv[1]) : 90;
  Frames frames;
  if (!simulateFrames(count, frames)) return efgsim::kExitSolver;
  Drawer d(frames);
  const fs::path dir = fs::temp_directory_path() / "efgsim-bench-render";
  fs::create_directories(dir);
  d.draw(0);  // warm-up
  const auto t0 = Clock::now();
  for (int k = 0; k < count; ++k) d.draw(k);
  const double drawRate = rate(t0, count);
  profileFrame(d, count);
  const double ffmpegRate = ffmpegAlone(d, count, dir);
  const double mp4Rate = moviePipeline(d, count, dir, render::MovieFormat::Mp4);
  const double webmRate = moviePipeline(d, count, dir, render::MovieFormat::WebM);
  const double gifRate = moviePipeline(d, count, dir, render::MovieFormat::Gif);
  const double pngRate = pngPipeline(d, count, dir);
  fs::remove_all(dir);
  fmt::print("frames {} at {}x{}\n", count, W, H);
  fmt::print("draw+read only      {:7.1f} frames/s\n", drawRate);
  fmt::print(
      "ffmpeg alone        {:7.1f} frames/s (libx264 veryfast, one thread, raw RGBA frames from "
      "memory)\n",
      ffmpegRate);
  fmt::print("MP4 pipeline        {:7.1f} frames/s ({:.0f} % of ffmpeg alone; target 85 %)\n",
             mp4Rate, 100.0 * mp4Rate / ffmpegRate);
  fmt::print("WebM pipeline       {:7.1f} frames/s (libvpx-vp9 realtime, one thread)\n", webmRate);
  fmt::print("GIF pipeline        {:7.1f} frames/s (palettegen/paletteuse)\n", gifRate);
  fmt::print("PNG pipeline        {:7.1f} frames/s (target 60)\n", pngRate);
  return efgsim::kExitDone;
}
