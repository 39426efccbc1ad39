#pragma once
// `efgsim render`: simulate a dynamic scene and draw frames at fixed intervals of simulated
// time (the steps land on them) into a movie (MP4, WebM or GIF, by ffmpeg) or a PNG sequence.
#include <string>
#include <vector>

#include "render/gl_context.hpp"
#include "tools/scene/scene_loader.hpp"

namespace efgsim {

struct RenderOptions {
  std::string out;   // *.mp4, *.webm, *.gif, or a directory for PNG frames
  bool png = false;  // a PNG sequence whatever out's extension
  double fps = 30.0;
  double speed = 1.0;  // frames every 1/(fps * speed) of simulated time
  int width = 1280, height = 720;
  bool overlay = true;
  bool nodes = true;       // node markers
  bool grid = false;       // --grid: a world grid (also [view] grid = true)
  std::vector<double> at;  // render only these times, one PNG each (t_<T>.png)
  bool events = false;     // --events: a frame at each end-stop engagement's start too
  render::GlBackend gl = render::GlBackend::Auto;  // --gl
};

// Returns the exit status (0, 1 output, 3 solver). Throws InputError for bad input (also an
// extension that is not written, or an ffmpeg without the encoder), before simulating.
int runRender(const Scene& scene, const Model& model, const RenderOptions& o);

}  // namespace efgsim
