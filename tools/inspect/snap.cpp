#include "tools/inspect/snap.hpp"

#include <fmt/format.h>

#include "engine/snapshot.hpp"
#include "io/output_path.hpp"
#include "render/image_output.hpp"
#include "render/offscreen_gl.hpp"
#include "render/overlay.hpp"
#include "render/scene_drawer.hpp"
#include "render/view.hpp"
#include "tools/common/overlay_data.hpp"
#include "tools/common/messages.hpp"

namespace efgsim {

void snapshotBounds(const Snapshot& snap, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  lo = snap.lower();
  hi = snap.upper();
  for (const auto& sp : snap.supports) {
    lo = lo.cwiseMin(sp.position);
    hi = hi.cwiseMax(sp.position);
  }
}

render::View sessionView(const InspectSession& session, const Eigen::Vector2d& lo,
                         const Eigen::Vector2d& hi, int width, int height) {
  const ViewSpec& v = session.scene().view;
  return v.given
             ? render::View::given(v.centre, v.width, width, height)
             : render::View::frame(lo, hi, width, height, 0.06, static_cast<int>(0.45 * height));
}

void drawSessionFrame(const InspectSession& session, const Snapshot& snap, const render::View& view,
                      render::Painter& painter, render::Overlay& overlay, int width, int height,
                      const std::string& caption, const std::function<void()>& more,
                      const std::function<void()>& input, float deltaTime) {
  render::OverlayData data = overlayData(session.dynamics(), session.state(), session.track());
  data.caption = caption;
  render::DrawOptions draw;
  draw.lineWidth = 5.0f * static_cast<float>(height) / 720.0f;
  draw.scaleBar = session.scene().view.scaleBar;
  draw.grid = session.scene().view.grid;
  render::drawSnapshot(painter, snap, view, draw);
  painter.flush(width, height);
  overlay.draw(data, true, more, input, deltaTime);
}

struct SnapRenderer::Gl {
  Gl(int w, int h, render::GlBackend backend) : context(w, h, backend), overlay(w, h, 30.0f) {}
  ~Gl() { context.makeCurrent(); }  // the painter and overlay free their GL objects in it
  render::OffscreenGl context;
  render::Painter painter;
  render::Overlay overlay;
};

SnapRenderer::SnapRenderer(render::GlBackend backend) : backend_(backend) {}
SnapRenderer::~SnapRenderer() = default;

void SnapRenderer::snap(const InspectSession& session, const std::string& file, int width,
                        int height, const std::string& caption) {
  // Refused before drawing: a directory, FIFO or device (a symlink's target is written).
  io::outputTarget(file);
  if (!gl_ || gl_->context.width() != width || gl_->context.height() != height) {
    gl_.reset();
    gl_ = std::make_unique<Gl>(width, height, backend_);
    if (!announced_)  // as efgsim render does, on standard error (scripts' output stays clean)
      printError("efgsim: gl {}: {}\n", gl_->context.context().description(),
                 gl_->context.context().renderer());
    announced_ = true;
  }
  const Snapshot snap = makeSnapshot(session.dynamics(), session.state(), 240);
  Eigen::Vector2d lo, hi;
  snapshotBounds(snap, lo, hi);
  // The current configuration, below the band of the panel (or the scene's [view]).
  const render::View view = sessionView(session, lo, hi, width, height);
  gl_->context.begin(1.0f, 1.0f, 1.0f);
  drawSessionFrame(session, snap, view, gl_->painter, gl_->overlay, width, height, caption);
  std::vector<std::uint8_t> rgba;
  gl_->context.read(rgba);
  render::writePng(file, width, height, rgba);
}

}  // namespace efgsim
