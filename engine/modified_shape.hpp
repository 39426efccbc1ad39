#pragma once
// The modified shape function N* of paper Sec. 3 (Eq. 13-19), generalised to any set of
// points: the parameter of a chosen node becomes the physical value of the field at a chosen
// point (both beam ends, Eq. 13; or an interior point x_k, last paragraph of Sec. 3).
#include <memory>
#include <vector>

#include "engine/shape_provider.hpp"

namespace efgsim {

struct PhysicalPoint {
  int node;  // index of the nodal parameter that is replaced
  double x;  // material coordinate where it becomes the physical value [length]
};

class ModifiedShape final : public ShapeProvider {
 public:
  // base: the plain shape functions N (usually MlsShape). points: distinct nodes and points.
  // Throws std::invalid_argument if the matrix [N_s(y_p)] of Eq. 14 is singular.
  ModifiedShape(std::shared_ptr<const ShapeProvider> base, std::vector<PhysicalPoint> points);

  // Physical values at both ends, the paper's N* (Eq. 16-19).
  static std::shared_ptr<ModifiedShape> atEnds(std::shared_ptr<const ShapeProvider> base);

  // The points of `existing` plus x, carried by the free node nearest to x; returns the node.
  static int addPoint(const ShapeProvider& base, std::vector<PhysicalPoint>& existing, double x);

  int nodeCount() const override { return base_->nodeCount(); }
  double nodePosition(int i) const override { return base_->nodePosition(i); }
  std::optional<double> physicalPoint(int i) const override;
  std::size_t maxSupport() const override { return maxSupport_; }
  // The base's evaluation is held in the same ShapeEval while the modified one is built.
  std::size_t evaluationCapacity() const override {
    return maxSupport_ + base_->evaluationCapacity();
  }
  void evaluate(double x, ShapeEval& out) const override { compute(x, out, false); }
  void evaluateSecond(double x, ShapeEval& out) const override { compute(x, out, true); }
  bool continuousDerivative() const override { return true; }
  const char* kind() const override { return "efg-modified"; }

  const ShapeProvider& base() const { return *base_; }
  const std::vector<PhysicalPoint>& points() const { return points_; }

 private:
  void compute(double x, ShapeEval& out, bool second) const;
  std::shared_ptr<const ShapeProvider> base_;
  std::vector<PhysicalPoint> points_;
  std::vector<int> slotOfNode_;  // node -> index p into points_, or -1
  std::vector<double> ainv_;     // (A_SS)^-1, m x m row-major, A_SS[p][q] = N_{s_q}(y_p)
  // C = (A_SS)^-1 A_SR in sparse rows: row q holds (column j, C[q][j]) for free nodes j.
  std::vector<std::vector<std::pair<int, double>>> c_;
  std::size_t maxSupport_ = 0;
};

}  // namespace efgsim
