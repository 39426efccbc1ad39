#pragma once
// `efgsim check`: validate a scene and print what it would model (tools/efgsim/model_report.hpp).
#include "engine/model.hpp"
#include "render/gl_context.hpp"
#include "tools/scene/scene_loader.hpp"

namespace efgsim {

// Returns kExitDone; a scene that run would refuse throws SceneError.
int runCheck(const Scene& scene, const Model& model);

// `check --render`: opens the context render would (backend b, 64x64) and prints its backend
// and GL renderer. Returns kExitDone; throws GlUnavailable.
int reportRenderer(render::GlBackend b);

}  // namespace efgsim
