#pragma once
// `efgsim check`: validate a scene and print what it would model (tools/efgsim/model_report.hpp).
#include "engine/model.hpp"
#include "tools/scene/scene_loader.hpp"

namespace efgsim {

// Returns kExitDone; a scene that run would refuse throws SceneError.
int runCheck(const Scene& scene, const Model& model);

}  // namespace efgsim
