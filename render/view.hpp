#pragma once
// World (length units, y up) to image pixels (y down): a fixed frame for a whole movie.
#include <Eigen/Core>

#include "render/painter.hpp"

namespace efgsim::render {

struct View {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // world point at the image centre
  double pixelsPerUnit = 1.0;
  int width = 1280, height = 720;
  float pixelX = 640.0f, pixelY = 360.0f;  // the image point where `centre` lands

  // Frames the box [lo, hi] with a margin (a fraction of the image on each side) into the
  // image below a band of `topInset` pixels (kept free for the overlay).
  static View frame(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int w, int h,
                    double margin = 0.08, int topInset = 0);
  // A view given by its centre and world width.
  static View given(const Eigen::Vector2d& centre, double worldWidth, int w, int h);

  Point toPixel(const Eigen::Vector2d& p) const {
    return {pixelX + static_cast<float>((p.x() - centre.x()) * pixelsPerUnit),
            pixelY - static_cast<float>((p.y() - centre.y()) * pixelsPerUnit)};
  }
};

}  // namespace efgsim::render
