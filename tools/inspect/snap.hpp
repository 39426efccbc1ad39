#pragma once
// `snap FILE.png`: the current frame of an inspect session with its overlay panel (state
// table, energy history, the command that made the snapshot). The GL context is made on the
// first snapshot and kept while the size stays the same.
#include <functional>
#include <memory>
#include <string>

#include "engine/snapshot.hpp"
#include "render/gl_context.hpp"
#include "render/overlay.hpp"
#include "render/painter.hpp"
#include "render/view.hpp"
#include "tools/inspect/session.hpp"

namespace efgsim {

// The beams' and supports' extent in snap [length].
void snapshotBounds(const Snapshot& snap, Eigen::Vector2d& lo, Eigen::Vector2d& hi);

// The framing of a session's frames: the scene's [view], else lo..hi below the band of the
// state panel (the top 45 %).
render::View sessionView(const InspectSession& session, const Eigen::Vector2d& lo,
                         const Eigen::Vector2d& hi, int width, int height);

// Draws snap (the session's state) into the current framebuffer as `snap` and `efgsim view` show
// it: the configuration in `view`, the overlay's legend and state panel with `caption`, and
// `more` / `input` passed on to Overlay::draw (efgsim view's control panel).
void drawSessionFrame(const InspectSession& session, const Snapshot& snap, const render::View& view,
                      render::Painter& painter, render::Overlay& overlay, int width, int height,
                      const std::string& caption, const std::function<void()>& more = {},
                      const std::function<void()>& input = {}, float deltaTime = 0.0f);

class SnapRenderer {
 public:
  // The OpenGL backend of every snapshot (efgsim inspect --gl); the first snapshot prints it.
  explicit SnapRenderer(render::GlBackend backend = render::GlBackend::Auto);
  ~SnapRenderer();
  // Throws render::RenderError or OutputError; never leaves a partial file under `file`.
  void snap(const InspectSession& session, const std::string& file, int width, int height,
            const std::string& caption);

 private:
  struct Gl;
  render::GlBackend backend_;
  bool announced_ = false;
  std::unique_ptr<Gl> gl_;
};

}  // namespace efgsim
