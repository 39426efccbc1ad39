// The paper's Fig. 6 study: tip deflection ratio w / w_ex of the cantilever against r / L for
// the three ways of imposing the clamp. Loads scenes/cantilever.toml (or the scene given),
// varies the support radius through --set and prints a markdown table.
#include <CLI/CLI.hpp>
#include <cmath>
#include <fmt/format.h>
#include <vector>

#include "engine/static_solver.hpp"
#include "tools/common/exit_status.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

int main(int argc, char** argv) {
  CLI::App app{"Tip deflection of the paper's cantilever (Sec. 6.1, Fig. 6) against r/L for the "
               "modified shape function, the penalty method and Lagrange multipliers"};
  std::string scenePath = "scenes/cantilever.toml";
  std::vector<double> ratios{0.101, 0.11, 0.125, 0.15, 0.2, 0.25, 0.3, 0.4,
                             0.5,   0.6,  0.7,   0.8,  0.9, 1.0};
  std::vector<std::string> extra;
  app.add_option("scene", scenePath, "Cantilever scene")->capture_default_str();
  app.add_option("--ratios", ratios, "Values of r/L")->delimiter(',');
  app.add_option("--set", extra, "Further overrides for every case, PATH=VALUE")->take_all();
  CLI11_PARSE(app, argc, argv);

  try {
    const Scene base = loadScene(scenePath, extra);
    const BeamSpec& b = base.spec.beams.at(0);
    const double L = (b.end - b.start).norm();
    const double EI = b.section.EI, GA = b.section.GA;
    double p = 0.0;
    for (const auto& l : base.spec.loads)
      if (l.kind == LoadSpec::Kind::Distributed) p += std::abs(l.q.y());
    const double wex = p * std::pow(L, 4) / (8.0 * EI);
    const double wtim = wex + p * L * L / (2.0 * GA);
    const std::string k = "beam." + b.name + ".discretization.";
    fmt::print("Cantilever {}: {} nodes, {} cells, {}-point Gauss; w_ex = pL^4/(8EI) = {:.6g}; "
               "Timoshenko w = {:.6g} (ratio {:.6f})\n\n",
               scenePath, b.disc.nodes.size(), b.disc.cells.size() - 1, b.disc.gauss, wex, wtim,
               wtim / wex);
    fmt::print("| r/L | r | modified N* | penalty (alpha = {:g}) | Lagrange multipliers |\n",
               b.disc.penalty);
    fmt::print("|---:|---:|---:|---:|---:|\n");
    for (double ratio : ratios) {
      std::vector<double> w;
      for (const char* method : {"modified", "penalty", "lagrange"}) {
        std::vector<std::string> sets = extra;
        sets.push_back(k + "support=" + fmt::format("{:.17g}", ratio * L));
        sets.push_back(k + "boundary=" + method);
        const Scene s = loadScene(scenePath, sets);
        const Model m = buildModel(s);
        const StaticResult r = solveStatic(m);
        if (!r.converged) {
          fmt::print(stderr, "r/L = {}: {}: {}\n", ratio, method, r.message);
          return kExitSolver;
        }
        w.push_back(-fieldAt(m.beams[0], r.d, m.beams[0].length)[1]);
      }
      fmt::print("| {:.3f} | {:.1f} | {:.6f} | {:.6f} | {:.6f} |\n", ratio, ratio * L, w[0] / wex,
                 w[1] / wex, w[2] / wex);
    }
  } catch (const SceneError& e) {
    fmt::print(stderr, "cantilever_study: {}\n", e.what());
    return kExitInput;
  }
  return kExitDone;
}
