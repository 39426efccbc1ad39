#include "tools/efgsim/render_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <optional>

#include "engine/simulator.hpp"
#include "tools/scene/run_setup.hpp"
#include "engine/snapshot.hpp"
#include "render/async_writer.hpp"
#include "render/image_output.hpp"
#include "render/offscreen_gl.hpp"
#include "render/overlay.hpp"
#include "render/scene_drawer.hpp"
#include "tools/common/frame_capture.hpp"
#include "tools/common/input_error.hpp"
#include "tools/common/interrupt.hpp"
#include "tools/common/output_files.hpp"
#include "tools/common/overlay_data.hpp"
#include "tools/common/paraview_output.hpp"
#include "tools/common/progress_bar.hpp"
#include "tools/efgsim/step_report.hpp"
#include "tools/common/messages.hpp"

namespace efgsim {
namespace fs = std::filesystem;

namespace {

using Movie = std::optional<render::MovieFormat>;

// -o NAME.pvd without --png: a ParaView series (of the frame times, or of the --at times),
// drawn by no GL context.
bool paraView(const RenderOptions& o) {
  return !o.png && isParaViewName(o.out);
}

// The movie format of -o NAME by its extension, or none for a directory of PNG frames (no
// extension, or --png) or a ParaView series (.pvd). --at chooses the times only: a movie of a
// few chosen instants is refused, as is any extension that is not written (status 2, listing
// what is); a directory whose name has an extension needs --png, with or without --at.
Movie outputFormat(const RenderOptions& o) {
  if (o.png || paraView(o)) return std::nullopt;
  const std::string ext = fs::path(o.out).extension().string();
  if (ext.empty()) return std::nullopt;
  if (const Movie m = render::movieFormatOf(ext)) {
    if (o.at.empty()) return m;
    throw InputError("-o " + o.out, "",
                     fmt::format("--at draws one PNG per requested time, not a {} movie; name a "
                                 "directory (no extension, or --png) for DIR/t_<T>.png, or "
                                 "NAME.pvd for a ParaView series at those times",
                                 render::movieFormatInfo(*m).what));
  }
  throw InputError(
      "-o " + o.out, "",
      fmt::format("efgsim does not write {} files; it writes {}", ext, render::acceptedOutputs()));
}

// --events needs events: an end stop to engage, and RK4, which locates them inside its steps
// (the adaptive pair and generalized-alpha do not). Refused before simulating (status 2): a render
// without the frames asked for would look like a run without contacts.
void checkEvents(const Scene& scene, const Model& model) {
  if (std::none_of(model.joints.begin(), model.joints.end(), [](const Joint& j) { return j.stop; }))
    throw InputError("--events", "",
                     fmt::format("{} has no joint with an end stop: there are no contact events "
                                 "to show",
                                 scene.file));
  if (model.solver.integrator != SolverSpec::Integrator::Rk4)
    throw InputError("--events", "",
                     fmt::format("{}: {} locates no contact events inside its steps; use --set "
                                 "solver.integrator=rk4",
                                 scene.file, locatesNoEvents(model.solver.integrator)));
}

// An --events frame in a movie is held this long [s of video], at least one frame.
constexpr double kEventHold = 0.5;

// Refuses options that cannot render (status 2) and says which movie is written, if any.
Movie checkOptions(const Scene& scene, const Model& model, const RenderOptions& o) {
  if (model.solver.kind != SolverKind::Dynamic)
    throw SceneError(scene.file, "solver.kind", "render needs a dynamic scene");
  if (!(o.fps > 0.0 && o.fps <= 240.0)) throw InputError("--fps", "", "must be in (0, 240]");
  if (!(o.speed > 0.0)) throw InputError("--speed", "", "must be positive");
  const Movie movie = outputFormat(o);
  // The size is input: refused here (status 2), not by the GL context or ffmpeg later.
  const std::string size = fmt::format("--size {}x{}", o.width, o.height);
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    throw InputError(size, "", "width and height must be 16 to 8192 pixels");
  if (movie && render::movieFormatInfo(*movie).evenSize && (o.width % 2 != 0 || o.height % 2 != 0))
    throw InputError(size, "", "an MP4 (yuv420p) needs an even width and height; or use --png");
  if (o.events) checkEvents(scene, model);
  return movie;
}

// Frame times: every 1/(fps * speed), or the requested --at times (one PNG each), sorted.
std::vector<double> frameTimes(const Model& model, const RenderOptions& o) {
  const double frameDt = 1.0 / (o.fps * o.speed);
  std::vector<double> times = o.at;
  std::sort(times.begin(), times.end());
  for (double t : times)
    if (!(t >= 0.0 && t <= model.solver.tEnd))
      throw InputError("--at", "",
                       fmt::format("time {} lies outside the run [0, {}]", t, model.solver.tEnd));
  if (times.empty()) {
    // Frame k at k * frameDt. Their count is checked as a double before it becomes a long and
    // a vector: --speed 1e300 asks for more frames than a long counts (0 frames and exit 0 were
    // written), --speed 1e6 for 10^9 snapshots in memory.
    constexpr double kMaxFrames = 100000;
    const double last = std::floor(model.solver.tEnd / frameDt + 1e-9);
    if (!(last < kMaxFrames))
      throw InputError("--speed", "",
                       fmt::format("--fps {:g} x --speed {:g} over t_end = {:g} asks "
                                   "for {:.3g} frames; at most {:g} are drawn",
                                   o.fps, o.speed, model.solver.tEnd, last + 1, kMaxFrames));
    // The last may pass t_end by a rounding: the run ends there, so does its frame.
    for (long k = 0; k <= static_cast<long>(last); ++k)
      times.push_back(std::min(static_cast<double>(k) * frameDt, model.solver.tEnd));
  }
  return times;
}

// Checks the output (ffmpeg on PATH with the encoder, the movie's or the frames' directory)
// before simulating.
void prepareOutputs(const RenderOptions& o, const Movie& movie) {
  if (movie) {
    const std::string ffmpeg = render::findOnPath("ffmpeg");
    if (ffmpeg.empty())
      throw OutputError("ffmpeg is not on PATH; install it (apt-get install ffmpeg) or use --png");
    const render::MovieFormatInfo& info = render::movieFormatInfo(*movie);
    bool has = false;
    try {
      has = render::ffmpegHasEncoder(ffmpeg, info.encoder);
    } catch (const render::RenderError& e) {
      throw OutputError(e.what());
    }
    if (!has)
      throw InputError("-o " + o.out, "",
                       fmt::format("{} has no {} encoder, which a {} needs; use another format "
                                   "or --png",
                                   ffmpeg, info.encoder, info.what));
    prepareOutputDir(fs::absolute(o.out).parent_path());
    io::outputTarget(o.out);  // not a directory, FIFO or device (a symlink's target is written)
  } else {
    prepareOutputDir(o.out);
  }
}

// Simulates first, keeping a frame at every frame time (the steps land on them), so that the
// view can frame the whole motion and stay fixed. Says so if a step fails or a Ctrl-C stops
// it; the frames so far are drawn anyway.
Captured simulate(const Dynamics& dyn, Simulator& sim, State& s, const std::vector<double>& times,
                  double tEnd, bool events, ProgressBar& bar) {
  Captured c = captureFrames(
      dyn, sim, s, times,
      [&](double t) { bar.update(0.5 * t / tEnd, fmt::format("simulating t = {:.3f}", t)); },
      events);
  if (!c.ok)
    printError("efgsim: the run failed: {}; rendering the frames so far\n", sim.failure().message);
  // Ctrl-C during the simulation stops it; the frames captured so far are still drawn (a
  // second Ctrl-C stops the drawing too), so that the movie is never empty.
  if (c.stopped) {
    printError("efgsim: interrupted at t = {:.4g}; drawing the {} frames so far\n", s.t,
               c.frames.size());
    clearInterrupt();
  }
  return c;
}

// The view: the scene's [view], or the bounding box of the whole run at the frame times
// (centerlines and supports) with a margin, leaving the band of the overlay's panel (about 290 of
// 720 pixels) free.
render::View viewOf(const Scene& scene, const RenderOptions& o, const std::vector<Frame>& frames) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  for (const Frame& f : frames) {
    if (f.contact >= 0) continue;  // --events frames: the view stays that of the frame times
    lo = lo.cwiseMin(f.snap.lower());
    hi = hi.cwiseMax(f.snap.upper());
    for (const auto& sp : f.snap.supports) {
      lo = lo.cwiseMin(sp.position);
      hi = hi.cwiseMax(sp.position);
    }
  }
  return scene.view.given
             ? render::View::given(scene.view.centre, scene.view.width, o.width, o.height)
             : render::View::frame(lo, hi, o.width, o.height, 0.06,
                                   static_cast<int>((o.overlay ? 0.40 : 0.12) * o.height));
}

// The file of each frame in a PNG directory: frame_NNNNNN.png numbered in the order of the frame
// times (t_<T>.png with --at), and for an --events frame event-t<T>.png, T its contact's start
// to 9 decimals (a second one at the same printed time gets -2, ...).
std::vector<std::string> pngNames(const RenderOptions& o, const std::vector<double>& times,
                                  const std::vector<Frame>& frames) {
  std::vector<std::string> names;
  std::size_t k = 0;
  for (const Frame& f : frames) {
    if (f.contact < 0) {
      names.push_back(o.at.empty() ? fmt::format("frame_{:06d}.png", k)
                                   : fmt::format("t_{:g}.png", times[k]));
      ++k;
      continue;
    }
    const std::string stem = fmt::format("event-t{:.9f}", f.data.t);
    std::string name = stem + ".png";
    for (int n = 2; std::find(names.begin(), names.end(), name) != names.end(); ++n)
      name = fmt::format("{}-{}.png", stem, n);
    names.push_back(name);
  }
  return names;
}

// The frames drawn and the drawing's wall time [s].
struct Drawn {
  std::size_t count = 0;
  double wall = 0.0;
};

// Draws the frames (until a Ctrl-C) and encodes them: the movie through ffmpeg's pipe, or one
// PNG each. Says so if interrupted.
Drawn drawFrames(render::OffscreenGl& gl, const Scene& scene, const RenderOptions& o,
                 const Movie& format, const std::vector<double>& times,
                 const std::vector<Frame>& frames, const render::View& view, ProgressBar& bar,
                 bool stoppedSimulating) {
  render::Painter painter;
  std::unique_ptr<render::Overlay> overlay;
  if (o.overlay)
    overlay = std::make_unique<render::Overlay>(o.width, o.height, static_cast<float>(o.fps));
  std::unique_ptr<render::MovieWriter> movie;
  if (format)
    movie = std::make_unique<render::MovieWriter>(o.out, o.width, o.height, o.fps, *format);
  const std::vector<std::string> names =
      format ? std::vector<std::string>{} : pngNames(o, times, frames);
  // An --events frame stays on screen for kEventHold of the movie.
  const long hold = std::max(1L, std::lround(kEventHold * o.fps));
  // Encoding (ffmpeg's pipe, or libpng) runs on a worker while the next frame is drawn.
  render::AsyncWriter writer([&](const render::AsyncWriter::Frame& f, long k) {
    if (movie)
      movie->write(f);
    else
      render::writePng(fs::path(o.out) / names[static_cast<std::size_t>(k)], o.width, o.height, f);
  });
  std::vector<std::uint8_t> copy;
  std::vector<std::uint8_t> rgba;
  std::size_t drawn = 0;
  render::DrawOptions draw;
  draw.nodes = o.nodes;
  draw.lineWidth = 5.0f * static_cast<float>(o.height) / 720.0f;
  draw.scaleBar = scene.view.scaleBar;
  draw.grid = o.grid || scene.view.grid;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < frames.size() && !interrupted(); ++k, ++drawn) {
    gl.begin(1.0f, 1.0f, 1.0f);
    render::drawSnapshot(painter, frames[k].snap, view, draw);
    painter.flush(o.width, o.height);
    if (overlay) overlay->draw(frames[k].data, true);
    gl.read(rgba);
    for (long n = 1; movie && frames[k].contact >= 0 && n < hold; ++n) {
      copy = rgba;  // push() takes the buffer
      writer.push(copy);
    }
    writer.push(rgba);
    bar.update(0.5 + 0.5 * static_cast<double>(k + 1) / static_cast<double>(frames.size()),
               fmt::format("frame {}/{}", k + 1, frames.size()));
  }
  writer.finish();
  if (movie) movie->finish();
  bar.done();
  if (interrupted() || stoppedSimulating)
    printError("efgsim: interrupted: {} finished with the {} frames drawn so far\n", o.out, drawn);
  return {drawn, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
}

// -o NAME.pvd: the states at the frame times (the steps land on them) as a ParaView series,
// written as the run goes and renamed when it ends (also after a failed or interrupted run:
// the frames so far, as a movie). No GL context: it works where none can be made.
int writeParaView(const Scene& scene, const Model& model, const RenderOptions& o,
                  const std::vector<double>& times) {
  ParaViewSeries series(o.out);  // refused before simulating
  const std::shared_ptr<const Dynamics> dynamics = buildDynamics(scene, model);
  const std::unique_ptr<Simulator> simulator = buildSimulator(scene, dynamics);
  reportStep(*simulator, model.solver);
  State s = dynamics->initialState();
  DeferInterrupts defer;
  ProgressBar bar("efgsim render");
  const auto t0 = std::chrono::steady_clock::now();
  // With --events the state at each engagement is one more time step of the series.
  const Landed r = landOnTimes(
      *simulator, s, times, [&](std::size_t, const State& at) { series.add(*dynamics, at); },
      [&](const State& after) {
        bar.update(after.t / model.solver.tEnd, fmt::format("simulating t = {:.3f}", after.t));
      },
      o.events ? EngageVisit([&](std::size_t, const State& at) { series.add(*dynamics, at); })
               : EngageVisit());
  bar.done();
  if (!r.ok)
    printError("efgsim: the run failed: {}; writing the frames so far\n",
               simulator->failure().message);
  if (r.stopped)
    printError("efgsim: interrupted at t = {:.4g}; writing the {} frames so far\n", s.t,
               series.frames());
  series.commit();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("{}: {} frames (ParaView, {}, t = 0 .. {:.3f}) in {:.2f} s -> {} and {}/\n",
             scene.file, series.frames(),
             o.at.empty() ? fmt::format("{:g} fps", o.fps) : std::string("at the --at times"), s.t,
             wall, o.out, series.directory().string());
  if (r.stopped) return kExitInterrupted;
  return r.ok ? 0 : 3;
}

}  // namespace

int runRender(const Scene& scene, const Model& model, const RenderOptions& o) {
  const Movie movie = checkOptions(scene, model, o);
  const std::vector<double> times = frameTimes(model, o);
  if (paraView(o)) return writeParaView(scene, model, o, times);
  // The GL context first: a --gl backend that cannot work here is said before anything is
  // written or simulated.
  render::OffscreenGl gl(o.width, o.height, o.gl);
  printError("efgsim: gl {}: {}\n", gl.context().description(), gl.context().renderer());
  prepareOutputs(o, movie);
  const std::shared_ptr<const Dynamics> dynamics = buildDynamics(scene, model);
  const std::unique_ptr<Simulator> simulator = buildSimulator(scene, dynamics);
  reportStep(*simulator, model.solver);
  State s = dynamics->initialState();
  // SIGINT and SIGTERM now stop the simulation or the drawing at the next frame.
  DeferInterrupts defer;
  ProgressBar bar("efgsim render");
  const Captured c = simulate(*dynamics, *simulator, s, times, model.solver.tEnd, o.events, bar);
  const render::View view = viewOf(scene, o, c.frames);
  const Drawn d = drawFrames(gl, scene, o, movie, times, c.frames, view, bar, c.stopped);
  const auto events = static_cast<std::size_t>(
      std::count_if(c.frames.begin(), c.frames.begin() + static_cast<long>(d.count),
                    [](const Frame& f) { return f.contact >= 0; }));
  fmt::print(
      "{}: {} frames{} ({}x{}, {:g} fps, t = 0 .. {:.3f}) in {:.2f} s ({:.1f} frames/s) -> {}\n",
      scene.file, d.count,
      o.events ? fmt::format(", {} of them at contact starts{}", events,
                             movie ? fmt::format(" (each held {:g} s)", kEventHold) : "")
               : "",
      o.width, o.height, o.fps, s.t, d.wall, static_cast<double>(d.count) / std::max(d.wall, 1e-9),
      o.out);
  if (interrupted() || c.stopped) return kExitInterrupted;
  return c.ok ? 0 : 3;
}

}  // namespace efgsim
