// efgsim: simulate planar flexible beams with the element free Galerkin method.
// Exit status (tools/common/exit_status.hpp): 0 done, 1 an output could not be written, 2 bad
// input (scene, --set, command line), 3 the solver failed (no output is written), 130
// interrupted. This file parses the command line and dispatches; each command has its file.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fmt/format.h>
#include <new>
#include <string>
#include <vector>

#include "render/gl_context.hpp"
#include "render/offscreen_gl.hpp"
#include "tools/common/exit_status.hpp"
#include "tools/common/input_error.hpp"
#include "tools/common/interrupt.hpp"
#include "tools/common/output_files.hpp"
#include "tools/efgsim/check_command.hpp"
#include "tools/efgsim/compare_command.hpp"
#include "tools/efgsim/render_command.hpp"
#include "tools/efgsim/run_command.hpp"
#include "tools/inspect/inspect_command.hpp"
#include "tools/view/view_command.hpp"
#include "tools/scene/scene_loader.hpp"
#include "tools/study/study_command.hpp"
#include "tools/common/messages.hpp"

namespace {

using namespace efgsim;

// Every command's options; run, render and check share the scene and its --set overrides.
struct CommandLine {
  RunOptions run;
  std::vector<std::string> sets;
  RenderOptions render;
  std::string sizeText = "1280x720";
  bool noOverlay = false, noNodes = false;
  std::string gl = "auto";   // --gl of render and check
  bool checkRender = false;  // check --render
  CompareOptions compare;
  InspectOptions inspect;
  ViewCommandOptions view;
  StudyOptions study;
  bool noPlots = false;
};

CLI::App* addRun(CLI::App& app, CommandLine& c) {
  auto* run = app.add_subcommand(
      "run",
      "Run a scene: static (summary.json, deformed.csv) or dynamic (history.csv, summary.json)");
  run->add_option("scene", c.run.scene, "Scene file (TOML, see docs/scene-format.md)")->required();
  run->add_option("--set", c.sets,
                  "Override a scene value, PATH=VALUE; entries of [[beam]], [[support]], [[load]] "
                  "by name or index, e.g. beam.cantilever.discretization.support=500")
      ->take_all();
  run->add_option("--out", c.run.out, "Output directory (default: out/<scene name>)");
  run->add_option("--shapes", c.run.shapeTimes,
                  "Dynamic scenes: times T1,T2,... at which the deformed centerlines are written "
                  "to shapes.csv")
      ->delimiter(',');
  return run;
}

CLI::App* addRender(CLI::App& app, CommandLine& c) {
  RenderOptions& ro = c.render;
  auto* render = app.add_subcommand("render",
                                    "Simulate a dynamic scene and render it headlessly to a movie "
                                    "(MP4, WebM, GIF: ffmpeg), PNG frames or a ParaView series");
  render->add_option("scene", c.run.scene, "Scene file (TOML)")->required();
  render
      ->add_option("-o,--output", ro.out,
                   "OUT.mp4 (H.264), OUT.webm (VP9), OUT.gif, OUT.pvd (ParaView: OUT_vtp/*.vtp, no "
                   "GL), or a directory (no extension) for frame_000000.png ...")
      ->required();
  render->add_flag("--png", ro.png,
                   "Write a PNG sequence into the directory OUT whatever its extension");
  render->add_option("--fps", ro.fps, "Frames per second of the movie")->capture_default_str();
  render
      ->add_option("--speed", ro.speed,
                   "Frames every 1/(fps*speed) of simulated time: one second of movie shows "
                   "1/speed seconds of motion")
      ->capture_default_str();
  render->add_option("--size", c.sizeText, "Image size WxH")->capture_default_str();
  render->add_option("--set", c.sets, "Override a scene value, PATH=VALUE")->take_all();
  render->add_flag("--no-overlay", c.noOverlay,
                   "No Dear ImGui overlay: neither the state panel nor the time label and legend "
                   "(the scale bar and --grid stay); frames that compare across rasterisers");
  render
      ->add_option("--at", ro.at,
                   "Only these times T1,T2,...: one PNG each, DIR/t_<T>.png, or with -o OUT.pvd "
                   "a ParaView series of them (the steps land on T)")
      ->delimiter(',');
  render->add_flag("--events", ro.events,
                   "Also a frame at each end-stop engagement's start, the state at its instant "
                   "(RK4 locates it inside the step): DIR/event-t<T>.png beside the PNG frames "
                   "(T the start to 9 decimals), in a movie at its place in time held for 0.5 s "
                   "of video, in a .pvd one more time step. A scene without end stops, or with "
                   "dopri5 or generalized_alpha (which locate no events), is refused");
  render->add_flag("--no-nodes", c.noNodes, "No node markers on the beams");
  render->add_flag("--grid", ro.grid,
                   "A light world grid behind the beams at the scale bar's spacing, with labelled "
                   "ticks on the bottom and right edges (also [view] grid = true)");
  render
      ->add_option("--gl", c.gl,
                   "OpenGL backend: auto (EGL, else OSMesa), egl (surfaceless) or osmesa")
      ->capture_default_str();
  return render;
}

CLI::App* addCompare(CLI::App& app, CompareOptions& co) {
  auto* compare = app.add_subcommand("compare",
                                     "Compare PNG images (or directories of them, matched by "
                                     "name): exit 0 match, 1 differ, 2 error");
  compare->add_option("ref", co.ref, "Reference PNG or directory")->required();
  compare->add_option("test", co.test, "PNG or directory to check")->required();
  compare->add_option("--threshold", co.threshold, "Largest per-channel difference ignored (0-255)")
      ->capture_default_str()
      ->check(CLI::Range(0, 255));
  compare->add_option("--max-pixels", co.maxPixels, "Differing pixels tolerated per image")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  compare->add_option("--diff", co.diffDir, "Write diff images (differing pixels in red) here");
  compare->add_flag("--json", co.json, "One line of JSON instead of the summary lines");
  return compare;
}

CLI::App* addInspect(CLI::App& app, InspectOptions& io) {
  auto* inspect = app.add_subcommand("inspect",
                                     "Step a dynamic scene interactively (or by a script), inspect "
                                     "its state, take snapshots, checkpoints");
  inspect->add_option("scene", io.scene, "Scene file (TOML)")->required();
  inspect->add_option("--set", io.sets, "Override a scene value, PATH=VALUE")->take_all();
  inspect->add_option(
      "--script", io.script,
      "Run the commands of this file and exit (also: commands piped on standard input)");
  inspect->add_flag("--echo", io.echo, "Print each command before its output");
  inspect
      ->add_option("--gl", io.gl,
                   "OpenGL backend of snapshots: auto (EGL, else OSMesa), egl or osmesa")
      ->capture_default_str();
  return inspect;
}

CLI::App* addView(CLI::App& app, ViewCommandOptions& vo) {
  auto* view = app.add_subcommand(
      "view",
      "Run an inspect session live in a browser: the frames as they are computed, a "
      "Dear ImGui control panel in them, a command line (docs/view.md)");
  view->add_option("scene", vo.scene, "Scene file (TOML)")->required();
  view->add_option("--set", vo.sets, "Override a scene value, PATH=VALUE")->take_all();
  view->add_option("--port", vo.port, "TCP port (0: a free one, printed)")->capture_default_str();
  view->add_option("--bind", vo.bind,
                   "Address to serve on (another than 127.0.0.1 is reachable from other machines: "
                   "warned)")
      ->capture_default_str();
  view->add_option("--size", vo.size, "Frame size WxH")->capture_default_str();
  view->add_option("--fps", vo.fps, "Frames drawn per second")->capture_default_str();
  view->add_option("--gl", vo.gl, "OpenGL backend: auto (EGL, else OSMesa), egl or osmesa")
      ->capture_default_str();
  return view;
}

CLI::App* addStudy(CLI::App& app, CommandLine& c) {
  StudyOptions& so = c.study;
  auto* study = app.add_subcommand("study",
                                   "Accuracy against cost: the cross product of --vary settings, "
                                   "each case's metrics, error and cost");
  study->add_option("scene", so.scene, "Scene file (TOML)");
  study
      ->add_option("--vary", so.vary, "PATH=V1,V2,... (coarse to fine; repeat for a cross product)")
      ->take_all();
  study
      ->add_option("--metric", so.metrics,
                   "COLUMN@T (history column at T), rms:COLUMN (over the run), contactN, or "
                   "BEAM.end.v (static)")
      ->take_all();
  study->add_option("--reference", so.reference,
                    "auto (the scene's [reference] closed form, else the finest = last case), "
                    "closed, finest, case:K, or a case.json / case directory");
  study->add_option("--jobs", so.jobs, "Cases run in parallel on this machine")
      ->capture_default_str();
  study->add_option("--set", so.sets, "Override a scene value in every case, PATH=VALUE")
      ->take_all();
  study->add_option("-o,--output", so.out,
                    "Study directory (study.json, cases/, study.csv, study.md, charts)");
  study->add_flag("--plan", so.plan,
                  "Print one self-contained command per case (for GNU Parallel or a Slurm array) "
                  "instead of running");
  study->add_option("--only", so.only, "Run only case K (what the --plan commands do)");
  study->add_option("--collect", so.collect,
                    "Merge the case results in DIR into the tables and charts");
  study->add_flag("--no-plots", c.noPlots, "No gnuplot charts");
  study->add_option(
      "--pivot", so.pivot,
      "ROW,COLUMN: two --vary settings (paths or their last parts); writes pivot.md, the metric "
      "with ROW's values as rows and COLUMN's as columns");
  study->add_option(
      "--pivot-cells", so.pivotCells,
      "What the --pivot cells show: value (default), ratio (value / reference), relative_error");
  return study;
}

CLI::App* addCheck(CLI::App& app, CommandLine& c) {
  auto* check = app.add_subcommand("check", "Validate a scene and print what it would model");
  check->add_option("scene", c.run.scene, "Scene file (TOML)")->required();
  check->add_option("--set", c.sets, "Override a scene value, PATH=VALUE")->take_all();
  check->add_flag("--render", c.checkRender,
                  "Also open the OpenGL context render would use; print its backend and renderer");
  check->add_option("--gl", c.gl, "With --render: auto, egl or osmesa")->capture_default_str();
  return check;
}

struct Commands {
  CLI::App *run, *render, *compare, *inspect, *view, *study, *check;
};

render::GlBackend glBackend(const std::string& text) {
  if (const auto b = render::parseGlBackend(text)) return *b;
  throw InputError("--gl " + text, "", "expected auto, egl or osmesa");
}

int dispatch(const Commands& cmd, CommandLine& c) {
  if (*cmd.inspect) return runInspect(c.inspect);
  if (*cmd.view) return runView(c.view);
  const render::GlBackend gl = glBackend(c.gl);  // refused before the scene is read
  if (*cmd.study) {
    c.study.plots = !c.noPlots;
    return runStudy(c.study);
  }
  const Scene scene = loadScene(c.run.scene, c.sets);
  const Model model = buildModel(scene);
  if (*cmd.check) {
    const int status = runCheck(scene, model);
    return c.checkRender ? reportRenderer(gl) : status;
  }
  if (*cmd.render) {
    RenderOptions& ro = c.render;
    ro.overlay = !c.noOverlay;
    ro.nodes = !c.noNodes;
    ro.gl = gl;
    if (std::sscanf(c.sizeText.c_str(), "%dx%d", &ro.width, &ro.height) != 2)
      throw InputError("--size " + c.sizeText, "", "expected WxH, e.g. 1280x720");
    return runRender(scene, model, ro);
  }
  return runScene(scene, model, c.run);
}

}  // namespace

int main(int argc, char** argv) {
  render::preferInlineRasterizer();  // before any thread: it sets an environment variable
  installInterruptHandlers();
  CLI::App app{
      "efgsim: planar flexible beams by the element free Galerkin method (EFG) with the modified "
      "shape function, FEM for comparison.\nExit status: 0 done, 1 output not written, 2 bad "
      "input, 3 solver failure."};
  app.require_subcommand(1);
  CommandLine c;
  Commands cmd{};
  cmd.run = addRun(app, c);
  cmd.render = addRender(app, c);
  cmd.compare = addCompare(app, c.compare);
  cmd.inspect = addInspect(app, c.inspect);
  cmd.view = addView(app, c.view);
  cmd.study = addStudy(app, c);
  cmd.check = addCheck(app, c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitDone : kExitInput;
  }
  if (*cmd.compare) return runCompare(c.compare);
  const std::string& scenePath = c.run.scene;
  try {
    return dispatch(cmd, c);
  } catch (const InputError& e) {
    printError("efgsim: {}\n", e.what());
    return kExitInput;
  } catch (const OutputError& e) {
    printError("efgsim: {}\n", e.what());
    return kExitOutput;
  } catch (const render::GlUnavailable& e) {
    // A backend the user named that cannot work here is bad input; auto finding none is not.
    const bool named = e.backend != render::GlBackend::Auto;
    if (named)
      printError("efgsim: --gl {}: {}\n", c.gl, e.reason);
    else
      printError("efgsim: render: {}\n", e.what());
    return named ? kExitInput : kExitOutput;
  } catch (const render::RenderError& e) {
    printError("efgsim: render: {}\n", e.what());
    return kExitOutput;
  } catch (const std::bad_alloc&) {
    printError("efgsim: {}: out of memory; the scene is too large for this machine\n", scenePath);
    return kExitOutput;
  } catch (const std::exception& e) {
    // Not expected: every input error is an InputError. Say so instead of aborting.
    printError("efgsim: {}: internal error: {}\n", scenePath, e.what());
    return kExitOutput;
  }
}
