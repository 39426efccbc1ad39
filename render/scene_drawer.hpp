#pragma once
// Draws a Snapshot: each beam's deformed centerline in its own colour, node markers, supports
// (pin, roller on a ground line, clamp), the joint's sleeve, the rail's end stops and the
// applied loads (force arrows, torque arcs), point masses (discs scaled by mass) and gravity (an
// arrow in the lower right corner).
#include <string>
#include <vector>

#include "engine/snapshot.hpp"
#include "render/painter.hpp"
#include "render/view.hpp"

namespace efgsim::render {

struct DrawOptions {
  bool nodes = true;
  float lineWidth = 5.0f;  // [pixels]
};

// The colour of beam i (also used by the legend).
Color beamColor(std::size_t i);

void drawSnapshot(Painter& p, const Snapshot& s, const View& v, const DrawOptions& o);

}  // namespace efgsim::render
