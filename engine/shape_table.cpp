#include "engine/shape_table.hpp"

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
  return t;
}

}  // namespace efgsim
