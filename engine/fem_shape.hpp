#pragma once
// Two-node linear finite elements (the interpolation of Simo and Vu-Quoc, 1986) as a shape
// provider: N_k = (x_{k+1} - x)/h, N_{k+1} = (x - x_k)/h on element [x_k, x_{k+1}].
#include <vector>

#include "engine/shape_provider.hpp"

namespace efgsim {

class FemShape final : public ShapeProvider {
 public:
  // nodes: strictly increasing material coordinates [length], at least 2.
  explicit FemShape(std::vector<double> nodes);

  int nodeCount() const override { return static_cast<int>(nodes_.size()); }
  double nodePosition(int i) const override { return nodes_[i]; }
  std::optional<double> physicalPoint(int i) const override { return nodes_[i]; }
  std::size_t maxSupport() const override { return 2; }
  // At a node shared by two elements, the element to the right is used (the left one at x_n).
  void evaluate(double x, ShapeEval& out) const override;
  // Piecewise linear: N'' = 0 inside elements (N' jumps at the nodes).
  void evaluateSecond(double x, ShapeEval& out) const override;
  bool continuousDerivative() const override { return false; }
  const char* kind() const override { return "fem"; }

  const std::vector<double>& nodes() const { return nodes_; }

 private:
  std::vector<double> nodes_;  // element vertices [length]
};

}  // namespace efgsim
