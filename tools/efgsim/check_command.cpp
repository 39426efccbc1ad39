#include "tools/efgsim/check_command.hpp"

#include <fmt/format.h>
#include <memory>

#include "render/offscreen_gl.hpp"
#include "tools/common/exit_status.hpp"
#include "tools/efgsim/model_report.hpp"
#include "tools/scene/run_setup.hpp"

namespace efgsim {

int runCheck(const Scene& scene, const Model& model) {
  // A dynamic scene builds its dynamics too (the mass matrix, the step): check then
  // finds what run would refuse, and reports the step against its stability limit.
  std::shared_ptr<const Dynamics> dyn;
  std::unique_ptr<Simulator> sim;
  if (model.solver.kind == SolverKind::Dynamic) {
    dyn = buildDynamics(scene, model);
    sim = buildSimulator(scene, dyn);
  }
  fmt::print("{}ok\n", modelReport(scene, model, dyn.get(), sim.get()));
  return kExitDone;
}

int reportRenderer(render::GlBackend b) {
  const render::OffscreenGl gl(64, 64, b);
  fmt::print("render: gl {}: {}\n", gl.context().description(), gl.context().renderer());
  return kExitDone;
}

}  // namespace efgsim
