#pragma once
// `efgsim run` for a dynamic scene: integrates the motion, writes history.csv as it goes and
// summary.json at the end (also after a failure, which it reports with exit status 3).
#include <filesystem>
#include <vector>

#include "engine/model.hpp"
#include "tools/scene/scene_loader.hpp"

namespace efgsim {

// shapeTimes: times at which the deformed centerlines go to shapes.csv (t, beam, s, x, y, u,
// v, phi); a time is taken at the first step that reaches it.
int runDynamic(const Scene& scene, const Model& model, const std::filesystem::path& out,
               std::vector<double> shapeTimes = {});

}  // namespace efgsim
