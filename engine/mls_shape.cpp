#include "engine/mls_shape.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/number_text.hpp"
#include "engine/weight.hpp"

namespace efgsim {
namespace {

// Number of nodes with |x - x_i| < r (strictly inside the support).
// Number of nodes with x - r < x_i < x + r (strictly inside the support), O(log n).
std::size_t countInside(const std::vector<double>& nodes, double x, double r) {
  const auto lo = std::upper_bound(nodes.begin(), nodes.end(), x - r);
  const auto hi = std::lower_bound(nodes.begin(), nodes.end(), x + r);
  return hi > lo ? static_cast<std::size_t>(hi - lo) : 0;
}

}  // namespace

MlsShape::MlsShape(std::vector<double> nodes, double r) : nodes_(std::move(nodes)), r_(r) {
  if (nodes_.size() >= 2) scale_ = std::min(r_, nodes_.back() - nodes_.front());
  if (nodes_.size() < 2) throw std::invalid_argument("MLS needs at least 2 nodes");
  for (std::size_t i = 1; i < nodes_.size(); ++i)
    if (!(nodes_[i] > nodes_[i - 1]))
      throw std::invalid_argument("MLS nodes must be strictly increasing");
  if (!(r_ > 0.0) || !std::isfinite(r_))
    throw std::invalid_argument("MLS support radius must be positive and finite");
  if (auto x = singularPoint(nodes_, r_))
    throw std::invalid_argument("MLS moment matrix A(x) is singular at x = " + roundTrip(*x));
  // Largest number of nodes inside an open interval of length 2r (two pointers).
  std::size_t lo = 0;
  for (std::size_t hi = 0; hi < nodes_.size(); ++hi) {
    while (nodes_[hi] - nodes_[lo] >= 2.0 * r_) ++lo;
    maxSupport_ = std::max(maxSupport_, hi - lo + 1);
  }
}

std::vector<double> MlsShape::regularNodes(int count, double length) {
  std::vector<double> x(count);
  for (int i = 0; i < count; ++i) x[i] = length * i / (count - 1);
  if (count > 0) x.back() = length;
  return x;
}

std::optional<double> MlsShape::singularPoint(const std::vector<double>& nodes, double r) {
  if (nodes.size() < 2) return nodes.empty() ? std::nullopt : std::optional<double>(nodes[0]);
  // The count of nodes inside the support is piecewise constant in x, changing only at
  // x_i +- r. Checking every breakpoint and the midpoint of every piece is exhaustive.
  const double a = nodes.front(), b = nodes.back();
  std::vector<double> pts{a, b};
  for (double xi : nodes) {
    pts.push_back(xi);
    if (xi - r > a && xi - r < b) pts.push_back(xi - r);
    if (xi + r > a && xi + r < b) pts.push_back(xi + r);
  }
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    if (countInside(nodes, pts[k], r) < 2) return pts[k];
    if (k + 1 < pts.size()) {
      const double mid = 0.5 * (pts[k] + pts[k + 1]);
      if (countInside(nodes, mid, r) < 2) return mid;
    }
  }
  return std::nullopt;
}

// Eq. 6-11 with the basis centred at the evaluation point and scaled by rho = min(r, x_n - x_1),
// p(y) = [1, (y - x)/rho]:
// the linear basis spans the same space for any centre, so N is unchanged, and A stays
// well-conditioned. With gamma = A^-1 p (so N_i = w_i gamma . p_i), the exact derivatives are
// gamma' = A^-1 (p' - A' gamma), i.e. (A^-1)' = -A^-1 A' A^-1, and
// gamma'' = A^-1 (p'' - 2 A' gamma' - A'' gamma) with p'' = 0; then
// N_i' = w_i' gamma . p_i + w_i gamma' . p_i and
// N_i'' = w_i'' gamma . p_i + 2 w_i' gamma' . p_i + w_i gamma'' . p_i.
void MlsShape::compute(double x, ShapeEval& out, bool second) const {
  out.clear();
  const auto first = std::upper_bound(nodes_.begin(), nodes_.end(), x - r_);
  // The weights of the nodes in the support, kept for the second pass where they fit (a
  // support of r = 5 h holds 11 nodes); beyond, the second pass evaluates them again.
  constexpr int kKept = 32;
  WeightValue kept[kKept];
  double a00 = 0, a01 = 0, a11 = 0, d00 = 0, d01 = 0, d11 = 0, e00 = 0, e01 = 0, e11 = 0;
  int count = 0;
  for (auto it = first; it != nodes_.end() && *it < x + r_; ++it, ++count) {
    const WeightValue w = quarticWeight(x, *it, r_);
    if (count < kKept) kept[count] = w;
    const double s = (*it - x) / scale_;
    a00 += w.w;
    a01 += w.w * s;
    a11 += w.w * s * s;
    d00 += w.dwdx;
    d01 += w.dwdx * s;
    d11 += w.dwdx * s * s;
    e00 += w.d2wdx2;
    e01 += w.d2wdx2 * s;
    e11 += w.d2wdx2 * s * s;
  }
  const double det = a00 * a11 - a01 * a01;
  assert(det > 0.0 && "A(x) singular: MlsShape validated the support radius");
  auto solve = [&](double b0, double b1, double& x0, double& x1) {
    x0 = (a11 * b0 - a01 * b1) / det;
    x1 = (-a01 * b0 + a00 * b1) / det;
  };
  // gamma = A^-1 [1, 0]
  double g0, g1;
  solve(1.0, 0.0, g0, g1);
  // gamma' = A^-1 (p' - A' gamma) with p' = [0, 1/r]
  double h0, h1;
  solve(-(d00 * g0 + d01 * g1), 1.0 / scale_ - (d01 * g0 + d11 * g1), h0, h1);
  double k0 = 0.0, k1 = 0.0;
  if (second)  // gamma'' = A^-1 (-2 A' gamma' - A'' gamma)
    solve(-2.0 * (d00 * h0 + d01 * h1) - (e00 * g0 + e01 * g1),
          -2.0 * (d01 * h0 + d11 * h1) - (e01 * g0 + e11 * g1), k0, k1);
  int k = 0;
  for (auto it = first; k < count; ++it, ++k) {
    const WeightValue w = k < kKept ? kept[k] : quarticWeight(x, *it, r_);
    if (w.w == 0.0 && w.dwdx == 0.0 && w.d2wdx2 == 0.0) continue;
    const double s = (*it - x) / scale_;
    const double gp = g0 + g1 * s;
    const double hp = h0 + h1 * s;
    const int i = static_cast<int>(it - nodes_.begin());
    if (second)
      out.push(i, w.w * gp, w.dwdx * gp + w.w * hp,
               w.d2wdx2 * gp + 2.0 * w.dwdx * hp + w.w * (k0 + k1 * s));
    else
      out.push(i, w.w * gp, w.dwdx * gp + w.w * hp);
  }
}

}  // namespace efgsim
