#pragma once
// Moving-least-squares shape functions of the element free Galerkin method (paper Eq. 3-11)
// with the linear basis p = [1, x] (Eq. 45) and the quartic spline weight (Eq. 12).
#include <optional>
#include <vector>

#include "engine/shape_provider.hpp"

namespace efgsim {

class MlsShape final : public ShapeProvider {
 public:
  // nodes: strictly increasing material coordinates [length]; r: support radius [length].
  // Throws std::invalid_argument if fewer than 2 nodes, nodes not increasing, r not positive,
  // or A(x) is singular somewhere on [nodes.front(), nodes.back()] (see singularPoint).
  MlsShape(std::vector<double> nodes, double r);

  // Regularly spaced nodes on [0, length].
  static std::vector<double> regularNodes(int count, double length);

  // A point of [x_1, x_n] where fewer than 2 nodes lie strictly inside the support, so that the
  // 2x2 moment matrix A(x) of Eq. 7 is singular; nullopt if there is none. With regular
  // spacing h this happens exactly when r <= h.
  static std::optional<double> singularPoint(const std::vector<double>& nodes, double r);

  int nodeCount() const override { return static_cast<int>(nodes_.size()); }
  double nodePosition(int i) const override { return nodes_[i]; }
  std::optional<double> physicalPoint(int) const override { return std::nullopt; }
  std::size_t maxSupport() const override { return maxSupport_; }
  void evaluate(double x, ShapeEval& out) const override { compute(x, out, false); }
  void evaluateSecond(double x, ShapeEval& out) const override { compute(x, out, true); }
  bool continuousDerivative() const override { return true; }
  const char* kind() const override { return "efg"; }

  double radius() const { return r_; }
  const std::vector<double>& nodes() const { return nodes_; }

 private:
  void compute(double x, ShapeEval& out, bool second) const;
  std::vector<double> nodes_;  // material coordinates x_i [length]
  double r_;                   // support radius r [length]
  double scale_ = 1.0;         // basis scale min(r, span), for a well-conditioned A [length]
  std::size_t maxSupport_ = 0;
};

}  // namespace efgsim
