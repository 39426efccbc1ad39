#include "tools/efgsim/run_command.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>

#include "engine/static_solver.hpp"
#include "tools/common/exit_status.hpp"
#include "tools/common/interrupt.hpp"
#include "tools/common/output_files.hpp"
#include "tools/efgsim/dynamic_run.hpp"
#include "tools/efgsim/static_report.hpp"
#include "tools/common/messages.hpp"

namespace efgsim {
namespace {

namespace fs = std::filesystem;

int runStatic(const Scene& scene, const Model& model, const fs::path& out, bool createdOut) {
  const auto t0 = std::chrono::steady_clock::now();
  const StaticResult r = solveStatic(model);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.converged) {
    printError("efgsim: {}: static solve failed: {}\n", scene.file, r.message);
    if (createdOut) removeIfEmpty(out);
    return kExitSolver;
  }
  {
    DeferInterrupts defer;  // a Ctrl-C now waits until both files are in place
    StagedOutput files(out);
    files.add("summary.json",
              staticSummary(scene.file, model, r, wall)
                      .dump(2, ' ', false, nlohmann::json::error_handler_t::replace) +
                  "\n");
    files.add("deformed.csv", deformedCsv(model, r.d));
    files.commit();
  }
  if (interrupted()) {
    printError("efgsim: interrupted after the results were written\n");
    return kExitInterrupted;
  }
  if (const std::string w = stabilityWarning(model, r); !w.empty())
    printError("efgsim: {}: warning: {}\n", scene.file, w);
  for (const Beam& b : model.beams) {
    const Eigen::Vector3d tip = fieldAt(b, r.d, b.length);
    fmt::print("{}.end: u = {:.10g}, v = {:.10g}, phi = {:.10g}\n", b.name, tip[0], tip[1], tip[2]);
  }
  fmt::print("wrote {} and {} ({:.3f} s)\n", (out / "summary.json").string(),
             (out / "deformed.csv").string(), wall);
  return kExitDone;
}

}  // namespace

int runScene(const Scene& scene, const Model& model, const RunOptions& o) {
  const fs::path out = o.out.empty() ? fs::path("out") / fs::path(o.scene).stem() : fs::path(o.out);
  if (model.solver.kind == SolverKind::Dynamic) return runDynamic(scene, model, out, o.shapeTimes);
  const bool created = prepareOutputDir(out);
  return runStatic(scene, model, out, created);
}

}  // namespace efgsim
