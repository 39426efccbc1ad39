#pragma once
// Shapes in pixel coordinates (x right, y down) with one small shader: thick polylines with
// round joins and caps, discs, polygons, arrows and arcs. Anti-aliasing is analytic: every
// vertex carries a distance d across the stroke (or from a disc's centre) and a half extent,
// and the fragment's coverage is clamp(extent + 0.5 - |d|, 0, 1). Each shape is drawn with
// its own stencil value so that no pixel is blended twice where its pieces overlap (segments,
// round joins): the joints show no overdraw, gaps or dashes.
#include <array>
#include <vector>

namespace efgsim::render {

struct Color {
  float r, g, b, a = 1.0f;
};
struct Point {
  float x, y;
};

class Painter {
 public:
  Painter();  // needs a current GL 3.3 context
  ~Painter();
  Painter(const Painter&) = delete;
  Painter& operator=(const Painter&) = delete;

  void polyline(const std::vector<Point>& pts, float width, Color c);
  void disc(Point c, float radius, Color col);
  void polygon(const std::vector<Point>& convex, Color c);
  void arrow(Point from, Point to, float width, Color c);
  // Arc of radius r around c from angle a0 to a1 (radians, counter-clockwise on screen when
  // a1 > a0 with y up), with an arrow head at a1.
  void arcArrow(Point c, float r, float a0, float a1, float width, Color col);

  // Draws everything queued into the bound framebuffer of size w x h, then clears the queue.
  void flush(int w, int h);

 private:
  // A vertex: position, colour, distance d and half extent e (solid: d = 0, e large).
  void vertex(Point p, Color c, float d, float e);
  void tri(Point a, Point b, Point c, Color col);  // solid
  void segments(const std::vector<Point>& p, float halfWidth, Color c);
  void beginShape();
  void endShape();
  std::vector<float> v_;                     // x, y, r, g, b, a, d, e per vertex
  std::vector<std::pair<int, int>> shapes_;  // vertex ranges drawn with one stencil value
  int shapeStart_ = 0;
  unsigned program_ = 0, vao_ = 0, vbo_ = 0;
  int scaleLoc_ = -1, interiorLoc_ = -1;
};

}  // namespace efgsim::render
