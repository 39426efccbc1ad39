// efgsim: simulate planar flexible beams with the element free Galerkin method.
// Exit status: 0 done, 1 an output could not be written, 2 bad input (scene, --set, command
// line), 3 the solver failed (no output is written).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <memory>

#include "render/offscreen_gl.hpp"
#include "tools/efgsim/compare_command.hpp"
#include "tools/efgsim/dynamic_run.hpp"
#include "tools/inspect/inspect_command.hpp"
#include "tools/study/study_command.hpp"
#include "tools/common/interrupt.hpp"
#include "tools/efgsim/model_report.hpp"
#include "tools/efgsim/render_command.hpp"
#include "tools/common/output_files.hpp"
#include "tools/scene/run_setup.hpp"
#include "tools/scene/scene_loader.hpp"
#include "tools/efgsim/static_report.hpp"

namespace {

using namespace efgsim;
namespace fs = std::filesystem;

constexpr int kExitOutput = 1, kExitInput = 2, kExitSolver = 3;

int runStatic(const Scene& scene, const Model& model, const fs::path& out, bool createdOut) {
  const auto t0 = std::chrono::steady_clock::now();
  const StaticResult r = solveStatic(model);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.converged) {
    fmt::print(stderr, "efgsim: {}: static solve failed: {}\n", scene.file, r.message);
    if (createdOut) removeIfEmpty(out);
    return kExitSolver;
  }
  {
    DeferInterrupts defer;  // a Ctrl-C now waits until both files are in place
    StagedOutput files(out);
    files.add("summary.json", staticSummary(scene.file, model, r, wall).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
    files.add("deformed.csv", deformedCsv(model, r.d));
    files.commit();
  }
  if (interrupted()) {
    fmt::print(stderr, "efgsim: interrupted after the results were written\n");
    return kExitInterrupted;
  }
  if (const std::string w = stabilityWarning(model, r); !w.empty())
    fmt::print(stderr, "efgsim: {}: warning: {}\n", scene.file, w);
  for (const Beam& b : model.beams) {
    const Eigen::Vector3d tip = fieldAt(b, r.d, b.length);
    fmt::print("{}.end: u = {:.10g}, v = {:.10g}, phi = {:.10g}\n", b.name, tip[0], tip[1],
               tip[2]);
  }
  fmt::print("wrote {} and {} ({:.3f} s)\n", (out / "summary.json").string(),
             (out / "deformed.csv").string(), wall);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  installInterruptHandlers();
  CLI::App app{
      "efgsim: planar flexible beams by the element free Galerkin method (EFG) with the modified "
      "shape function, FEM for comparison.\nExit status: 0 done, 1 output not written, 2 bad "
      "input, 3 solver failure."};
  app.require_subcommand(1);
  std::string scenePath;
  std::vector<std::string> sets;
  std::string outDir;

  auto* run = app.add_subcommand("run", "Run a scene: static (summary.json, deformed.csv) or dynamic (history.csv, summary.json)");
  run->add_option("scene", scenePath, "Scene file (TOML, see docs/scene-format.md)")->required();
  run->add_option("--set", sets,
                  "Override a scene value, PATH=VALUE; entries of [[beam]], [[support]], [[load]] "
                  "by name or index, e.g. beam.cantilever.discretization.support=500")
      ->take_all();
  run->add_option("--out", outDir, "Output directory (default: out/<scene name>)");
  std::vector<double> shapeTimes;
  run->add_option("--shapes", shapeTimes,
                  "Dynamic scenes: times T1,T2,... at which the deformed centerlines are written "
                  "to shapes.csv")
      ->delimiter(',');

  RenderOptions ro;
  std::string sizeText = "1280x720";
  bool noOverlay = false;
  auto* render = app.add_subcommand(
      "render", "Simulate a dynamic scene and render it headlessly to an MP4 movie (ffmpeg) or PNG frames");
  render->add_option("scene", scenePath, "Scene file (TOML)")->required();
  render->add_option("-o,--output", ro.out, "OUT.mp4, or a directory for frame_000000.png ...")->required();
  render->add_flag("--png", ro.png, "Write a PNG sequence into OUT even if it ends in .mp4");
  render->add_option("--fps", ro.fps, "Frames per second of the movie")->capture_default_str();
  render->add_option("--speed", ro.speed, "Frames every 1/(fps*speed) of simulated time: one second of movie shows 1/speed seconds of motion")->capture_default_str();
  render->add_option("--size", sizeText, "Image size WxH")->capture_default_str();
  render->add_option("--set", sets, "Override a scene value, PATH=VALUE")->take_all();
  render->add_flag("--no-overlay", noOverlay, "No Dear ImGui state panel (the time label and legend stay)");
  render->add_option("--at", ro.at,
                     "Only these times T1,T2,...: one PNG each, DIR/t_<T>.png (the first step at or after T)")
      ->delimiter(',');
  bool noNodes = false;
  render->add_flag("--no-nodes", noNodes, "No node markers on the beams");

  CompareOptions co;
  auto* compare = app.add_subcommand(
      "compare", "Compare PNG images (or directories of them, matched by name): exit 0 match, 1 differ, 2 error");
  compare->add_option("ref", co.ref, "Reference PNG or directory")->required();
  compare->add_option("test", co.test, "PNG or directory to check")->required();
  compare->add_option("--threshold", co.threshold, "Largest per-channel difference ignored (0-255)")
      ->capture_default_str()->check(CLI::Range(0, 255));
  compare->add_option("--max-pixels", co.maxPixels, "Differing pixels tolerated per image")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  compare->add_option("--diff", co.diffDir, "Write diff images (differing pixels in red) here");
  compare->add_flag("--json", co.json, "One line of JSON instead of the summary lines");

  InspectOptions io;
  auto* inspect = app.add_subcommand(
      "inspect", "Step a dynamic scene interactively (or by a script), inspect its state, take snapshots, checkpoints");
  inspect->add_option("scene", io.scene, "Scene file (TOML)")->required();
  inspect->add_option("--set", io.sets, "Override a scene value, PATH=VALUE")->take_all();
  inspect->add_option("--script", io.script, "Run the commands of this file and exit (also: commands piped on standard input)");
  inspect->add_flag("--echo", io.echo, "Print each command before its output");

  StudyOptions so;
  bool noPlots = false;
  auto* study = app.add_subcommand(
      "study", "Accuracy against cost: the cross product of --vary settings, each case's metrics, error and cost");
  study->add_option("scene", so.scene, "Scene file (TOML)");
  study->add_option("--vary", so.vary, "PATH=V1,V2,... (coarse to fine; repeat for a cross product)")->take_all();
  study->add_option("--metric", so.metrics,
                    "COLUMN@T (history column at T), rms:COLUMN (over the run), contactN, or BEAM.end.v (static)")
      ->take_all();
  study->add_option("--reference", so.reference,
                    "auto (the scene's [reference] closed form, else the finest = last case), closed, finest, case:K, or a case.json / case directory");
  study->add_option("--jobs", so.jobs, "Cases run in parallel on this machine")->capture_default_str();
  study->add_option("--set", so.sets, "Override a scene value in every case, PATH=VALUE")->take_all();
  study->add_option("-o,--output", so.out, "Study directory (study.json, cases/, study.csv, study.md, charts)");
  study->add_flag("--plan", so.plan, "Print one self-contained command per case (for GNU Parallel or a Slurm array) instead of running");
  study->add_option("--only", so.only, "Run only case K (what the --plan commands do)");
  study->add_option("--collect", so.collect, "Merge the case results in DIR into the tables and charts");
  study->add_flag("--no-plots", noPlots, "No gnuplot charts");

  auto* check = app.add_subcommand("check", "Validate a scene and print what it would model");
  check->add_option("scene", scenePath, "Scene file (TOML)")->required();
  check->add_option("--set", sets, "Override a scene value, PATH=VALUE")->take_all();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitInput;
  }
  if (*compare) return runCompare(co);
  try {
    if (*inspect) return runInspect(io);
    if (*study) {
      so.plots = !noPlots;
      return runStudy(so);
    }
    const Scene scene = loadScene(scenePath, sets);
    const Model model = buildModel(scene);
    if (*check) {
      // A dynamic scene builds its dynamics too (the mass matrix, the step): check then
      // finds what run would refuse, and reports the step against its stability limit.
      std::unique_ptr<Dynamics> dyn;
      std::unique_ptr<Simulator> sim;
      if (model.solver.kind == SolverKind::Dynamic) {
        dyn = buildDynamics(scene, model);
        sim = buildSimulator(scene, *dyn);
      }
      fmt::print("{}ok\n", modelReport(scene, model, dyn.get(), sim.get()));
      return 0;
    }
    if (*render) {
      ro.overlay = !noOverlay;
      ro.nodes = !noNodes;
      if (std::sscanf(sizeText.c_str(), "%dx%d", &ro.width, &ro.height) != 2)
        throw SceneError("--size " + sizeText, "", "expected WxH, e.g. 1280x720");
      return runRender(scene, model, ro);
    }
    const fs::path out = outDir.empty() ? fs::path("out") / fs::path(scenePath).stem() : fs::path(outDir);
    if (model.solver.kind == SolverKind::Dynamic) return runDynamic(scene, model, out, shapeTimes);
    const bool created = prepareOutputDir(out);
    return runStatic(scene, model, out, created);
  } catch (const SceneError& e) {
    fmt::print(stderr, "efgsim: {}\n", e.what());
    return kExitInput;
  } catch (const OutputError& e) {
    fmt::print(stderr, "efgsim: {}\n", e.what());
    return kExitOutput;
  } catch (const render::RenderError& e) {
    fmt::print(stderr, "efgsim: render: {}\n", e.what());
    return kExitOutput;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "efgsim: {}: out of memory; the scene is too large for this machine\n",
               scenePath);
    return kExitOutput;
  } catch (const std::exception& e) {
    // Not expected: every input error is a SceneError. Say so instead of aborting.
    fmt::print(stderr, "efgsim: {}: internal error: {}\n", scenePath, e.what());
    return kExitOutput;
  }
}
