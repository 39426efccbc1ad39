#include "tools/efgsim/step_report.hpp"
#include "tools/common/messages.hpp"

#include <cmath>
#include <fmt/format.h>

namespace efgsim {

std::string stepNote(const Simulator& sim, const SolverSpec& spec) {
  const StepLimit& l = sim.initialLimit();
  const char* which = l.verlet ? "impulse split's (Stormer-Verlet)" : "RK4";
  if (spec.autoDt)
    return fmt::format(
        "efgsim: solver.dt = \"auto\": dt = {:.6g} ({:g} x the {} stability limit "
        "{:.6g} at t = 0, highest frequency {:.6g} rad/time)",
        sim.dt(), kAutoStepSafety, which, l.limit(), l.omegaMax);
  // Generalized-alpha is implicit: the explicit limit bounds none of its steps (the loader
  // refuses dt = "auto" for it); said for information where dt exceeds it.
  if (sim.implicit()) {
    if (std::isfinite(l.limit()) && spec.dt > l.limit())
      return fmt::format(
          "efgsim: note: solver.dt = {:g} exceeds the explicit {} stability limit dt = {:.6g} "
          "estimated at t = 0 (highest frequency {:.6g} rad/time); generalized_alpha is "
          "implicit and may step beyond it (omega dt = {:.3g} at the highest frequency; its "
          "spectral radius tends to rho_inf = {:g} as omega dt grows)",
          spec.dt, which, l.limit(), l.omegaMax, l.omegaMax * spec.dt, spec.rhoInf);
    return {};
  }
  if (spec.integrator == SolverSpec::Integrator::Rk4 && std::isfinite(l.limit()) &&
      spec.dt > l.limit())
    return fmt::format(
        "efgsim: warning: solver.dt = {:g} exceeds the {} stability limit dt = "
        "{:.6g} estimated at t = 0 (highest frequency {:.6g} rad/time); the run "
        "will likely blow up. solver.dt = \"auto\" would take {:.6g}",
        spec.dt, which, l.limit(), l.omegaMax, l.autoStep());
  return {};
}

void reportStep(const Simulator& sim, const SolverSpec& spec) {
  const std::string note = stepNote(sim, spec);
  if (!note.empty()) printError("{}\n", note);
}

}  // namespace efgsim
