// Benchmarks of the explicit step (not tests): RK4 steps per second for the flying spaghetti
// at the paper's resolution, and the cost per step against the number of nodes at a fixed
// support-to-spacing ratio (it must grow linearly). Each batch restarts from the same state.
//   ./build/tools/efgsim_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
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
void runModel(benchmark::State& bs, Model model, double t0, bool stableDt, long batch) {
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(model));
  const Dynamics& dyn = *dynamics;
  SolverSpec spec = model.solver;
  if (spec.autoDt) spec = Simulator(dynamics, spec).solver();  // dt = "auto" resolved
  if (stableDt) {
    Simulator probe(dynamics, spec);
    spec.dt = 0.5 * probe.stableStep(dyn.initialState());
  }
  spec.tEnd = 1e9 * spec.dt;  // never reached: batches restart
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
  if (sim.implicit()) {  // counted over the warm-up too: per implicit step of the whole run
    const NewtonCounts& n = sim.newtonCounts();
    const double per = 1.0 / static_cast<double>(std::max(1L, n.steps));
    bs.counters["newton_iterations_per_step"] = static_cast<double>(n.iterations) * per;
    bs.counters["residuals_per_step"] = static_cast<double>(n.residuals) * per;
    bs.counters["factorizations_per_step"] = static_cast<double>(n.factorizations) * per;
  }
}

void runSteps(benchmark::State& bs, const std::vector<std::string>& sets, double t0, bool stableDt,
              const char* sceneName = "flying_spaghetti.toml", long batch = 1000) {
  runModel(bs, buildModel(loadScene(scenePath(sceneName), sets)), t0, stableDt, batch);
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

// Issue 16's speed target: the spaghetti with generalized-alpha at dt = 1e-2 (rho_inf 0.9),
// at least 40,000 steps/s on one core.
void BM_SpaghettiAlphaStep(benchmark::State& bs) {
  runSteps(bs, {"solver.integrator=generalized_alpha", "solver.dt=1e-2"}, 1.0, false);
}
BENCHMARK(BM_SpaghettiAlphaStep);

// Generalized-alpha on the joint across the first contacts (dt = 1e-3: the steps are cut where
// the stop engages and releases) and on the slender cantilever at 100 times the RK4 limit.
void BM_JointAlphaStepAcrossContact(benchmark::State& bs) {
  runSteps(bs, {"solver.integrator=generalized_alpha"}, 1.345, false, "translational_joint.toml",
           30);
}
BENCHMARK(BM_JointAlphaStepAcrossContact);

void BM_SlenderCantileverAlphaStep(benchmark::State& bs) {
  runSteps(bs, {"solver.dt=2.784e-5"}, 0.05, false, "slender_cantilever.toml", 1000);
}
BENCHMARK(BM_SlenderCantileverAlphaStep);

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

// The mechanisms of issue 13 at their scenes' resolution: the slider-crank (31 coordinates,
// dt = 4e-4; target 50,000 steps/s) and the four-bar (55, dt = "auto"), after 0.5 s of motion.
void BM_SliderCrankStep(benchmark::State& bs) {
  runSteps(bs, {}, 0.5, false, "slider_crank.toml", 500);
}
BENCHMARK(BM_SliderCrankStep);

void BM_FourBarStep(benchmark::State& bs) {
  runSteps(bs, {}, 0.5, false, "four_bar.toml", 500);
}
BENCHMARK(BM_FourBarStep);

// A chain of `links` flexible links of 5 EFG nodes each (r = 2.5 h), length 1 each, along X,
// pinned to each other and the first to the ground, a constant force at the free end: the
// pins keep the mass matrix one narrow band, so the cost per step must be linear in links.
Model pinnedChain(int links) {
  ModelSpec spec;
  for (int k = 0; k < links; ++k) {
    BeamSpec b;
    b.name = "link" + std::to_string(k);
    b.start = {static_cast<double>(k), 0.0};
    b.end = {k + 1.0, 0.0};
    b.section = {1e4, 1e4, 50.0};
    b.rhoA = 1.0;
    b.rhoI = 0.01;
    for (int i = 0; i < 5; ++i) b.disc.nodes.push_back(i / 4.0);
    b.disc.cells = b.disc.nodes;
    b.disc.support = 2.5 / 4.0;
    spec.beams.push_back(b);
    if (k > 0) {
      PinSpec p;
      p.name = "pin" + std::to_string(k);
      p.beamA = k - 1;
      p.atA = 1.0;
      p.beamB = k;
      p.atB = 0.0;
      p.key = "joint." + p.name;
      spec.pins.push_back(p);
    }
  }
  SupportSpec ground;
  ground.fix = {true, true, false};
  ground.key = "support.ground";
  spec.supports.push_back(ground);
  LoadSpec pull;
  pull.beam = links - 1;
  pull.at = 1.0;
  pull.force = {0.0, -1.0};
  pull.key = "load.pull";
  spec.loads.push_back(pull);
  spec.solver.kind = SolverKind::Dynamic;
  return Model::build(spec);
}

void BM_PinnedChainStep(benchmark::State& bs) {
  const int links = static_cast<int>(bs.range(0));
  runModel(bs, pinnedChain(links), 0.0, true, 200);
  bs.SetComplexityN(links);
}
BENCHMARK(BM_PinnedChainStep)
    ->Arg(10)
    ->Arg(25)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Complexity(benchmark::oN);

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
