#include "engine/modified_shape.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace efgsim {
namespace {

// Adds (n, dn, d2n) to the entry of `index` among e's entries from `from` on (kept ascending),
// inserting it if absent. Entries before `from` are not touched.
void accumulate(ShapeEval& e, std::size_t from, int index, double n, double dn, double d2n,
                bool second) {
  auto it =
      std::lower_bound(e.index.begin() + static_cast<std::ptrdiff_t>(from), e.index.end(), index);
  const auto k = it - e.index.begin();
  if (it != e.index.end() && *it == index) {
    e.N[k] += n;
    e.dN[k] += dn;
    if (second) e.d2N[k] += d2n;
    return;
  }
  e.index.insert(it, index);
  e.N.insert(e.N.begin() + k, n);
  e.dN.insert(e.dN.begin() + k, dn);
  if (second) e.d2N.insert(e.d2N.begin() + k, d2n);
}

// Drops the first n entries of e (no allocation: the vectors keep their capacity).
void dropFront(ShapeEval& e, std::size_t n, bool second) {
  const auto d = static_cast<std::ptrdiff_t>(n);
  e.index.erase(e.index.begin(), e.index.begin() + d);
  e.N.erase(e.N.begin(), e.N.begin() + d);
  e.dN.erase(e.dN.begin(), e.dN.begin() + d);
  if (second) e.d2N.erase(e.d2N.begin(), e.d2N.begin() + d);
}

}  // namespace

ModifiedShape::ModifiedShape(std::shared_ptr<const ShapeProvider> base,
                             std::vector<PhysicalPoint> points)
    : base_(std::move(base)), points_(std::move(points)) {
  const int n = base_->nodeCount();
  const int m = static_cast<int>(points_.size());
  slotOfNode_.assign(n, -1);
  for (int p = 0; p < m; ++p) {
    const int s = points_[p].node;
    if (s < 0 || s >= n) throw std::invalid_argument("modified shape: node index out of range");
    if (slotOfNode_[s] >= 0) throw std::invalid_argument("modified shape: node used twice");
    slotOfNode_[s] = p;
  }
  // Eq. 13: U_p = sum_i N_i(y_p) u_i, split into A_SS (replaced nodes) and A_SR (the rest).
  Eigen::MatrixXd ass = Eigen::MatrixXd::Zero(m, m);
  std::vector<std::vector<std::pair<int, double>>> asr(m);
  ShapeEval e;
  e.reserve(base_->evaluationCapacity());
  for (int p = 0; p < m; ++p) {
    base_->evaluate(points_[p].x, e);
    for (std::size_t k = 0; k < e.size(); ++k) {
      const int j = e.index[k];
      if (slotOfNode_[j] >= 0)
        ass(p, slotOfNode_[j]) = e.N[k];
      else
        asr[p].emplace_back(j, e.N[k]);
    }
  }
  // Eq. 14 and 19: the inverse exists iff W* = det A_SS != 0 (for two ends).
  Eigen::FullPivLU<Eigen::MatrixXd> lu(ass);
  if (m > 0 && (!lu.isInvertible() || lu.rcond() < 1e3 * std::numeric_limits<double>::epsilon()))
    throw std::invalid_argument("modified shape: N_s(y_p) matrix (Eq. 14) is singular");
  const Eigen::MatrixXd inv = m > 0 ? Eigen::MatrixXd(lu.inverse()) : Eigen::MatrixXd();
  ainv_.resize(static_cast<std::size_t>(m) * m);
  for (int p = 0; p < m; ++p)
    for (int q = 0; q < m; ++q) ainv_[p * m + q] = inv(p, q);
  // C = A_SS^-1 A_SR, kept sparse by row.
  c_.assign(m, {});
  for (int q = 0; q < m; ++q) {
    std::vector<double> dense(n, 0.0);
    for (int p = 0; p < m; ++p)
      for (auto [j, v] : asr[p]) dense[j] += inv(q, p) * v;
    for (int j = 0; j < n; ++j)
      if (dense[j] != 0.0) c_[q].emplace_back(j, dense[j]);
  }
  maxSupport_ = base_->maxSupport() + static_cast<std::size_t>(m);
  for (const auto& row : c_) maxSupport_ += row.size();
  maxSupport_ = std::min<std::size_t>(maxSupport_, n);
}

std::shared_ptr<ModifiedShape> ModifiedShape::atEnds(std::shared_ptr<const ShapeProvider> base) {
  const int n = base->nodeCount();
  std::vector<PhysicalPoint> pts{{0, base->nodePosition(0)}, {n - 1, base->nodePosition(n - 1)}};
  return std::make_shared<ModifiedShape>(std::move(base), std::move(pts));
}

int ModifiedShape::addPoint(const ShapeProvider& base, std::vector<PhysicalPoint>& existing,
                            double x) {
  for (const auto& p : existing)
    if (p.x == x) return p.node;
  int best = -1;
  double bestDist = std::numeric_limits<double>::infinity();
  for (int i = 0; i < base.nodeCount(); ++i) {
    const bool used = std::any_of(existing.begin(), existing.end(),
                                  [i](const PhysicalPoint& p) { return p.node == i; });
    const double d = std::abs(base.nodePosition(i) - x);
    if (!used && d < bestDist) {
      best = i;
      bestDist = d;
    }
  }
  if (best < 0) throw std::invalid_argument("modified shape: no free node left for a point");
  existing.push_back({best, x});
  return best;
}

std::optional<double> ModifiedShape::physicalPoint(int i) const {
  const int p = slotOfNode_[i];
  if (p < 0) return std::nullopt;
  return points_[p].x;
}

// Eq. 17-18 in matrix form: N*_{s_p}(x) = sum_q N_{s_q}(x) (A_SS^-1)_{qp} and, for the other
// nodes, N*_j(x) = N_j(x) - sum_q N_{s_q}(x) C_{qj}. With the two ends this is exactly Eq. 17.
// The base functions are evaluated into `out` itself (entries [0, nb)), the modified ones are
// built behind them and the base entries dropped at the end: no scratch outside `out`, whose
// capacity evaluationCapacity() covers both.
void ModifiedShape::compute(double x, ShapeEval& out, bool second) const {
  out.reserve(evaluationCapacity());
  if (second)
    base_->evaluateSecond(x, out);
  else
    base_->evaluate(x, out);
  const std::size_t nb = out.size();
  const int m = static_cast<int>(points_.size());
  for (std::size_t k = 0; k < nb; ++k)
    if (slotOfNode_[out.index[k]] < 0) {
      if (second)
        out.push(out.index[k], out.N[k], out.dN[k], out.d2N[k]);
      else
        out.push(out.index[k], out.N[k], out.dN[k]);
    }
  for (std::size_t k = 0; k < nb; ++k) {
    const int q = slotOfNode_[out.index[k]];
    if (q < 0) continue;
    const double nq = out.N[k], dnq = out.dN[k];
    const double d2nq = second ? out.d2N[k] : 0.0;
    for (int p = 0; p < m; ++p) {
      const double a = ainv_[q * m + p];
      accumulate(out, nb, points_[p].node, nq * a, dnq * a, d2nq * a, second);
    }
    for (auto [j, c] : c_[q]) accumulate(out, nb, j, -nq * c, -dnq * c, -d2nq * c, second);
  }
  dropFront(out, nb, second);
}

}  // namespace efgsim
