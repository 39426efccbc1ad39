#pragma once
// `efgsim run`: a static scene's summary.json and deformed.csv, or a dynamic scene's
// history.csv and summary.json (tools/efgsim/dynamic_run.hpp).
#include <string>
#include <vector>

#include "engine/model.hpp"
#include "tools/scene/scene_loader.hpp"

namespace efgsim {

struct RunOptions {
  std::string scene;               // the scene file, as given
  std::string out;                 // output directory (empty: out/<scene name>)
  std::vector<double> shapeTimes;  // dynamic scenes: times of the centerlines in shapes.csv
};

// Returns the exit status (tools/common/exit_status.hpp).
int runScene(const Scene& scene, const Model& model, const RunOptions& o);

}  // namespace efgsim
