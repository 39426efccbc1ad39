#pragma once
// `efgsim run` for a dynamic scene: integrates the motion, writes history.csv as it goes and
// summary.json at the end (also after a failure, which it reports with exit status 3).
#include <filesystem>

#include "engine/model.hpp"
#include "tools/scene/scene_loader.hpp"

namespace efgsim {

int runDynamic(const Scene& scene, const Model& model, const std::filesystem::path& out);

}  // namespace efgsim
