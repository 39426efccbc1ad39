// The fuzz target: arbitrary bytes to the scene loader and the --set parser, then Model::build
// (and Dynamics::build for dynamic scenes), which is where values are checked against each
// other. Input: the scene text, optionally followed by a line "%%set" and then one
// PATH=VALUE per line. Bad input may only end in a SceneError that names where it is; another
// exception, a crash, a sanitizer report or a hang is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "engine/dynamics.hpp"
#include "tools/scene/scene_loader.hpp"
#include "fuzz/fuzz_util.hpp"

namespace {

// lines() and small() (models are built only while at most 64 nodes and 512 Gauss points:
// a scene within the documented limits may take seconds to tabulate, which is cost, not a bug;
// the loader's own limits are exercised at any size, since they refuse before building) are
// fuzz_util.hpp's, shared with the other targets.
using efgsim::fuzz::lines;
using efgsim::fuzz::small;

// A SceneError must say where: the scene file (file:line:column or the file) or the --set.
void checkLocated(const efgsim::SceneError& e) {
  if (e.location.rfind("fuzz.toml", 0) != 0 && e.location.rfind("--set ", 0) != 0) std::abort();
  if (e.message.empty()) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  static const std::string kSeparator = "\n%%set\n";
  const std::size_t cut = input.find(kSeparator);
  const std::string text = input.substr(0, cut);
  const std::vector<std::string> sets = cut == std::string::npos
                                            ? std::vector<std::string>{}
                                            : lines(input.substr(cut + kSeparator.size()));
  try {
    const efgsim::Scene scene = efgsim::parseScene(text, "fuzz.toml", sets);
    if (!small(scene)) return 0;
    const efgsim::Model model = efgsim::buildModel(scene);
    if (model.solver.kind == efgsim::SolverKind::Dynamic) {
      try {
        efgsim::Dynamics::build(model);
      } catch (const efgsim::ModelError& e) {
        throw efgsim::locate(scene, e);
      }
    }
  } catch (const efgsim::SceneError& e) {
    checkLocated(e);
  }
  return 0;
}
