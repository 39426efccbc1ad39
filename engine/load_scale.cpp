#include "engine/load_scale.hpp"

#include <algorithm>
#include <cmath>

namespace efgsim {

std::optional<LoadScale> largestLoad(const Model& model, double t) {
  std::optional<LoadScale> best;
  for (const LoadSpec& l : model.loads) {
    const Beam& b = model.beams[l.beam];
    const double L = b.length, EI = b.section.EI, f = std::abs(l.history.factor(t));
    const bool point = l.kind == LoadSpec::Kind::Point;
    const double a = std::max(l.at, L - l.at);  // a point load's distance from the clamp
    // The component across the undeformed axis (direction phi0 + pi/2).
    const Eigen::Vector2d normal(-std::sin(b.phi0), std::cos(b.phi0));
    const double across = std::abs(normal.dot(point ? l.force : l.q));
    // (component, magnitude, rotation per unit magnitude) of the load's two parts.
    const struct {
      const char* name;
      double value, perUnit;
    } parts[] = {
        {point ? "transverse force" : "transverse distributed force", f * across,
         point ? a * a / (2.0 * EI) : L * L * L / (6.0 * EI)},
        {point ? "moment" : "distributed moment", f * std::abs(point ? l.moment : l.m),
         point ? a / EI : L * L / (2.0 * EI)},
    };
    for (const auto& p : parts) {
      if (!(p.value > 0.0)) continue;
      const double rotation = p.value * p.perUnit;
      if (!best || rotation > best->rotation)
        best = LoadScale{l.key, b.name, p.name, p.value, rotation};
    }
  }
  return best;
}

}  // namespace efgsim
