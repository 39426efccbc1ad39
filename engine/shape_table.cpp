#include "engine/shape_table.hpp"

#include <algorithm>
#include <limits>

#include "engine/quadrature.hpp"

namespace efgsim {

ShapeTable ShapeTable::build(const ShapeProvider& shape, const std::vector<double>& cells,
                             int gauss) {
  const GaussRule rule = gaussLegendre(gauss);
  ShapeTable t;
  t.start.push_back(0);
  ShapeEval e;
  e.reserve(shape.evaluationCapacity());
  for (std::size_t c = 0; c + 1 < cells.size(); ++c) {
    const double mid = 0.5 * (cells[c] + cells[c + 1]);
    const double half = 0.5 * (cells[c + 1] - cells[c]);
    for (int g = 0; g < gauss; ++g) {
      const double x = mid + half * rule.xi[g];
      shape.evaluate(x, e);
      t.x.push_back(x);
      t.weight.push_back(half * rule.weight[g]);
      for (std::size_t k = 0; k < e.size(); ++k) {
        t.index.push_back(e.index[k]);
        t.N.push_back(e.N[k]);
        t.dN.push_back(e.dN[k]);
      }
      t.start.push_back(static_cast<int>(t.index.size()));
    }
  }
  t.buildWindows();
  return t;
}

void ShapeTable::buildWindows() {
  const int P = points();
  width = nodes = 0;
  // Entries that are exact zeros (the modified shape function lists the far end's node with
  // N = N' = 0 at points near the other end) add nothing to any sum and are left out: they
  // would widen a window to the whole beam.
  auto zero = [&](int k) { return N[k] == 0.0 && dN[k] == 0.0; };
  for (int g = 0; g < P; ++g) {
    int lo = std::numeric_limits<int>::max(), hi = -1;
    for (int k = start[g]; k < start[g + 1]; ++k)
      if (!zero(k)) {
        lo = std::min(lo, index[k]);
        hi = std::max(hi, index[k]);
      }
    nodes = std::max(nodes, hi + 1);
    if (hi >= lo) width = std::max(width, hi - lo + 1);
  }
  first.assign(P, 0);
  Nw.assign(static_cast<std::size_t>(P) * width, 0.0);
  dNw.assign(Nw.size(), 0.0);
  for (int g = 0; g < P; ++g) {
    int lo = nodes;
    for (int k = start[g]; k < start[g + 1]; ++k)
      if (!zero(k)) lo = std::min(lo, index[k]);
    first[g] = std::max(0, std::min(lo, nodes - width));
    for (int k = start[g]; k < start[g + 1]; ++k) {
      if (zero(k)) continue;
      const std::size_t at = static_cast<std::size_t>(g) * width + (index[k] - first[g]);
      Nw[at] += N[k];
      dNw[at] += dN[k];
    }
  }
}

}  // namespace efgsim
