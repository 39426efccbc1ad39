// Benchmarks of the explicit step (not tests): RK4 steps per second for the flying spaghetti
// at the paper's resolution, and the cost per step against the number of nodes at a fixed
// support-to-spacing ratio (it must grow linearly). Each batch restarts from the same state.
//   ./build/tools/efgsim_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "engine/simulator.hpp"
#include "tools/scene/scene_loader.hpp"

namespace {

using namespace efgsim;

std::string scenePath(const char* name = "flying_spaghetti.toml") {
  return std::string(EFGSIM_SOURCE_DIR) + "/scenes/" + name;
}

// Advances the scene to t0 under load so that the benchmark steps a deformed, moving beam;
// every `batch` steps it restarts from that state (untimed).
void runSteps(benchmark::State& bs, const std::vector<std::string>& sets, double t0, bool stableDt,
              const char* sceneName = "flying_spaghetti.toml", long batch = 1000) {
  Scene scene = loadScene(scenePath(sceneName), sets);
  Model model = buildModel(scene);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(model));
  const Dynamics& dyn = *dynamics;
  SolverSpec spec = model.solver;
  if (stableDt) {
    Simulator probe(dynamics, spec);
    spec.dt = 0.5 * probe.stableStep(dyn.initialState());
  }
  spec.tEnd = 1e9;
  Simulator sim(dynamics, spec);
  State s = dyn.initialState();
  while (s.t < t0)
    if (!sim.advance(s)) bs.SkipWithError("the warm-up run failed");
  const State start = s;
  long steps = 0;
  for (auto _ : bs) {
    if (!sim.advance(s)) {
      bs.SkipWithError("step failed");
      break;
    }
    if (++steps % batch == 0) {  // restart from the same state, untimed
      bs.PauseTiming();
      s = start;
      bs.ResumeTiming();
    }
  }
  bs.SetItemsProcessed(bs.iterations());
  bs.counters["dofs"] = dyn.size();
  bs.counters["dt"] = spec.dt;
  bs.counters["substeps_per_step"] =
      benchmark::Counter(static_cast<double>(sim.substeps()) / static_cast<double>(steps));
}

// The paper's resolution: EFG, 11 nodes, 10 cells, r = 5, 3-point Gauss, dt = 1e-3.
void BM_SpaghettiRk4Step(benchmark::State& bs) {
  runSteps(bs, {}, 1.0, false);
}
BENCHMARK(BM_SpaghettiRk4Step);

void BM_SpaghettiRk4StepFem(benchmark::State& bs) {
  runSteps(bs, {"beam.spaghetti.discretization.method=fem"}, 1.0, false);
}
BENCHMARK(BM_SpaghettiRk4StepFem);

// The translational joint at the paper's resolution (43 generalized coordinates): steps with
// the stop free (t = 0.2 .. 0.7), and steps across the first contacts (t = 1.345 .. 1.375), where
// the engaged stop is sub-stepped.
void BM_JointStepFree(benchmark::State& bs) {
  runSteps(bs, {}, 0.2, false, "translational_joint.toml", 500);
}
BENCHMARK(BM_JointStepFree);

void BM_JointStepAcrossContact(benchmark::State& bs) {
  runSteps(bs, {}, 1.345, false, "translational_joint.toml", 30);
}
BENCHMARK(BM_JointStepAcrossContact);

void BM_JointStepAcrossContactImpulse(benchmark::State& bs) {
  runSteps(bs, {"solver.end_stop_integration=impulse"}, 1.345, false, "translational_joint.toml",
           30);
}
BENCHMARK(BM_JointStepAcrossContactImpulse);

void BM_JointStepFreeConstantMass(benchmark::State& bs) {
  runSteps(bs, {"solver.joint_mass=constant"}, 0.2, false, "translational_joint.toml", 500);
}
BENCHMARK(BM_JointStepFreeConstantMass);

// Cost per step against nodes, r = 5 h as in the paper's case (h = 1, r = 5), cells = nodes - 1.
void BM_StepCostVsNodes(benchmark::State& bs) {
  const int n = static_cast<int>(bs.range(0));
  const double h = 10.0 / (n - 1);
  runSteps(bs,
           {"beam.spaghetti.discretization.nodes=" + std::to_string(n),
            "beam.spaghetti.discretization.cells=" + std::to_string(n - 1),
            "beam.spaghetti.discretization.support=" + std::to_string(5.0 * h)},
           0.0, true);
  bs.SetComplexityN(n);
}
BENCHMARK(BM_StepCostVsNodes)
    ->Arg(11)
    ->Arg(21)
    ->Arg(41)
    ->Arg(81)
    ->Arg(161)
    ->Arg(321)
    ->Arg(641)
    ->Arg(1281)
    ->Complexity(benchmark::oN);

}  // namespace

BENCHMARK_MAIN();
