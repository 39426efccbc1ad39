#include "engine/load_scale.hpp"

#include <cmath>

namespace efgsim {

std::optional<LoadScale> largestLoad(const Model& model, double t) {
  std::optional<LoadScale> best;
  for (const LoadSpec& l : model.loads) {
    const Beam& b = model.beams[l.beam];
    const double L = b.length, EI = b.section.EI, f = std::abs(l.history.factor(t));
    const bool point = l.kind == LoadSpec::Kind::Point;
    // (component, magnitude, rotation per unit magnitude) of the load's two parts.
    const struct {
      const char* name;
      double value, perUnit;
    } parts[] = {
        {point ? "force" : "distributed force", f * (point ? l.force.norm() : l.q.norm()),
         point ? L * L / (2.0 * EI) : L * L * L / (6.0 * EI)},
        {point ? "moment" : "distributed moment", f * std::abs(point ? l.moment : l.m),
         point ? L / EI : L * L / (2.0 * EI)},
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
