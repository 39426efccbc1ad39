#pragma once
// `efgsim render`: simulate a dynamic scene and draw frames at fixed intervals of simulated
// time into an MP4 (ffmpeg) or a PNG sequence.
#include <string>
#include <vector>

#include "render/gl_context.hpp"
#include "tools/scene/scene_loader.hpp"

namespace efgsim {

struct RenderOptions {
  std::string out;         // *.mp4, or a directory for PNG frames
  bool png = false;        // force a PNG sequence
  double fps = 30.0;
  double speed = 1.0;      // frames every 1/(fps * speed) of simulated time
  int width = 1280, height = 720;
  bool overlay = true;
  bool nodes = true;       // node markers
  std::vector<double> at;  // render only these times, one PNG each (t_<T>.png)
  render::GlBackend gl = render::GlBackend::Auto;  // --gl
};

// Returns the exit status (0, 1 output, 3 solver). Throws InputError for bad input.
int runRender(const Scene& scene, const Model& model, const RenderOptions& o);

}  // namespace efgsim
