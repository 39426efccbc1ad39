#include "render/view.hpp"

#include <algorithm>

namespace efgsim::render {

View View::frame(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int w, int h, double margin,
                 int topInset) {
  View v;
  v.width = w;
  v.height = h;
  v.centre = 0.5 * (lo + hi);
  const Eigen::Vector2d size = (hi - lo).cwiseMax(Eigen::Vector2d::Constant(1e-9));
  const double usable = 1.0 - 2.0 * margin;
  const int free = std::max(h - topInset, h / 4);
  v.pixelsPerUnit = std::min(usable * w / size.x(), usable * free / size.y());
  v.pixelX = 0.5f * static_cast<float>(w);
  v.pixelY = static_cast<float>(h - free) + 0.5f * static_cast<float>(free);
  return v;
}

View View::given(const Eigen::Vector2d& centre, double worldWidth, int w, int h) {
  View v;
  v.width = w;
  v.height = h;
  v.centre = centre;
  v.pixelsPerUnit = w / worldWidth;
  v.pixelX = 0.5f * static_cast<float>(w);
  v.pixelY = 0.5f * static_cast<float>(h);
  return v;
}

}  // namespace efgsim::render
