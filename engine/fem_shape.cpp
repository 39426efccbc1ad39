#include "engine/fem_shape.hpp"

#include <algorithm>
#include <stdexcept>

namespace efgsim {

FemShape::FemShape(std::vector<double> nodes) : nodes_(std::move(nodes)) {
  if (nodes_.size() < 2) throw std::invalid_argument("FEM needs at least 2 nodes");
  for (std::size_t i = 1; i < nodes_.size(); ++i)
    if (!(nodes_[i] > nodes_[i - 1]))
      throw std::invalid_argument("FEM nodes must be strictly increasing");
}

void FemShape::evaluate(double x, ShapeEval& out) const {
  out.clear();
  const auto n = static_cast<int>(nodes_.size());
  int k = static_cast<int>(std::upper_bound(nodes_.begin(), nodes_.end(), x) - nodes_.begin()) - 1;
  k = std::clamp(k, 0, n - 2);
  const double h = nodes_[k + 1] - nodes_[k];
  out.push(k, (nodes_[k + 1] - x) / h, -1.0 / h);
  out.push(k + 1, (x - nodes_[k]) / h, 1.0 / h);
}

void FemShape::evaluateSecond(double x, ShapeEval& out) const {
  evaluate(x, out);
  out.d2N.assign(out.size(), 0.0);
}

}  // namespace efgsim
