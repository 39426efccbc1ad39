// Benchmark of the rendering pipeline (not a test): at 1280x720, frames per second of
//   draw      drawing a frame and reading it back (scene, overlay, 4x MSAA resolve),
//   mp4       the whole pipeline into an MP4 (draw, then ffmpeg on a worker's pipe),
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
#include "render/image_output.hpp"
#include "render/offscreen_gl.hpp"
#include "render/overlay.hpp"
#include "render/scene_drawer.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
extern "C" void glFinish();
static void glFinishForBench() { glFinish(); }

int main(int argc, char** argv) {
  const int count = argc > 1 ? std::atoi(argv[1]) : 90;
  const int W = 1280, H = 720;
  const Scene scene = loadScene(std::string(EFGSIM_SOURCE_DIR) + "/scenes/translational_joint.toml");
  const Model model = buildModel(scene);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(model));
  const Dynamics& dyn = *dynamics;
  Simulator sim(dynamics, model.solver);
  State s = dyn.initialState();
  std::vector<Snapshot> snaps;
  std::vector<render::OverlayData> data;
  OverlayTrack track;
  const double frameDt = model.solver.tEnd / (count - 1);
  while (static_cast<int>(snaps.size()) < count) {
    if (s.t >= static_cast<double>(snaps.size()) * frameDt - 1e-12) {
      snaps.push_back(makeSnapshot(dyn, s, 240));
      track.sample(dyn, s, true);
      data.push_back(overlayData(dyn, s, track));
    }
    if (!sim.finished(s) && !sim.advance(s)) return efgsim::kExitSolver;
    if (sim.finished(s) && static_cast<int>(snaps.size()) < count) {
      snaps.push_back(snaps.back());
      data.push_back(data.back());
    }
  }
  render::OffscreenGl gl(W, H);
  render::Painter painter;
  render::Overlay overlay(W, H, 30.0f);
  const render::View view = render::View::frame({-5, -1}, {21, 6}, W, H, 0.06, static_cast<int>(0.4 * H));
  std::vector<std::uint8_t> rgba;
  auto draw = [&](int k) {
    gl.begin(1, 1, 1);
    render::drawSnapshot(painter, snaps[k], view, {});
    painter.flush(W, H);
    overlay.draw(data[k], true);
    gl.read(rgba);
  };
  auto rate = [](Clock::time_point t0, int n) {
    return n / std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const fs::path dir = fs::temp_directory_path() / "efgsim-bench-render";
  fs::create_directories(dir);
  draw(0);  // warm-up
  auto t0 = Clock::now();
  for (int k = 0; k < count; ++k) draw(k);
  const double drawRate = rate(t0, count);
  // Where a frame's time goes.
  double tClear = 0, tScene = 0, tOverlay = 0, tRead = 0;
  for (int k = 0; k < count; ++k) {
    auto a = Clock::now();
    gl.begin(1, 1, 1);
    glFinishForBench();
    auto b = Clock::now();
    render::drawSnapshot(painter, snaps[k], view, {});
    painter.flush(W, H);
    glFinishForBench();
    auto c = Clock::now();
    overlay.draw(data[k], true);
    glFinishForBench();
    auto d = Clock::now();
    gl.read(rgba);
    auto e = Clock::now();
    tClear += std::chrono::duration<double>(b - a).count();
    tScene += std::chrono::duration<double>(c - b).count();
    tOverlay += std::chrono::duration<double>(d - c).count();
    tRead += std::chrono::duration<double>(e - d).count();
  }
  fmt::print("per frame: clear {:.1f} ms, scene {:.1f} ms, overlay {:.1f} ms, read back {:.1f} ms\n",
             1e3 * tClear / count, 1e3 * tScene / count, 1e3 * tOverlay / count, 1e3 * tRead / count);
  // ffmpeg alone on the same frames, from memory.
  std::vector<std::vector<std::uint8_t>> raw;
  for (int k = 0; k < count; ++k) {
    draw(k);
    raw.push_back(rgba);
  }
  // ffmpeg alone: the best of two runs after a warm-up (its start-up and the page cache would
  // otherwise count against it).
  double ffmpegRate = 0.0;
  for (int run = 0; run < 3; ++run) {
    t0 = Clock::now();
    {  // the same writer thread as the pipeline, fed from memory instead of drawing
      render::Mp4Writer movie(dir / "alone.mp4", W, H, 30.0);
      render::AsyncWriter writer([&](const render::AsyncWriter::Frame& f, long) { movie.write(f); });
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
  t0 = Clock::now();
  {
    render::Mp4Writer movie(dir / "pipeline.mp4", W, H, 30.0);
    render::AsyncWriter writer([&](const render::AsyncWriter::Frame& f, long) { movie.write(f); });
    for (int k = 0; k < count; ++k) {
      draw(k);
      writer.push(rgba);
    }
    writer.finish();
    movie.finish();
  }
  const double mp4Rate = rate(t0, count);
  t0 = Clock::now();
  {
    render::AsyncWriter writer([&](const render::AsyncWriter::Frame& f, long k) {
      render::writePng(dir / fmt::format("frame_{:06d}.png", k), W, H, f);
    });
    for (int k = 0; k < count; ++k) {
      draw(k);
      writer.push(rgba);
    }
    writer.finish();
  }
  const double pngRate = rate(t0, count);
  fs::remove_all(dir);
  fmt::print("frames {} at {}x{}\n", count, W, H);
  fmt::print("draw+read only      {:7.1f} frames/s\n", drawRate);
  fmt::print("ffmpeg alone        {:7.1f} frames/s (libx264 veryfast, one thread, raw RGBA frames from memory)\n", ffmpegRate);
  fmt::print("MP4 pipeline        {:7.1f} frames/s ({:.0f} % of ffmpeg alone; target 85 %)\n", mp4Rate,
             100.0 * mp4Rate / ffmpegRate);
  fmt::print("PNG pipeline        {:7.1f} frames/s (target 60)\n", pngRate);
  return efgsim::kExitDone;
}
