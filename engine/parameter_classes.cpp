#include "engine/parameter_classes.hpp"

#include <cmath>

namespace efgsim {

ParameterClasses::ParameterClasses(int n)
    : parent_(n), weight_(n, 1.0), fixed_(n, 0), members_(n, 1) {
  for (int i = 0; i < n; ++i) parent_[i] = i;
}

// Path walk without compression (the classes are small: a few parameters per joint point).
ParameterClasses::Root ParameterClasses::find(int i) const {
  double w = 1.0;
  while (parent_[i] != i) {
    w *= weight_[i];
    i = parent_[i];
  }
  return {i, w};
}

void ParameterClasses::fix(int i) {
  fixed_[find(i).root] = 1;
}

bool ParameterClasses::fixed(int i) const {
  return fixed_[find(i).root] != 0;
}

bool ParameterClasses::tied(int i) const {
  return members_[find(i).root] > 1;
}

ParameterClasses::Join ParameterClasses::join(int a, int b, double ratio) {
  const Root ra = find(a), rb = find(b);
  if (ra.root == rb.root) {
    // d_a = wa d_r and d_b = wb d_r: the relation holds already if wa = ratio wb.
    const double implied = ra.weight / rb.weight;
    if (fixed_[ra.root] || std::abs(implied - ratio) <= 1e-12 * std::abs(ratio))
      return Join::Redundant;
    return Join::Contradicts;
  }
  if (fixed_[ra.root] && fixed_[rb.root]) return Join::Redundant;
  // d_ra = d_a / wa = ratio wb d_rb / wa.
  parent_[ra.root] = rb.root;
  weight_[ra.root] = ratio * rb.weight / ra.weight;
  fixed_[rb.root] = fixed_[rb.root] || fixed_[ra.root];
  members_[rb.root] += members_[ra.root];
  return Join::Joined;
}

void ParameterClasses::number(std::vector<int>& freeIndex, std::vector<double>& freeScale,
                              int& freeSize) const {
  const int n = static_cast<int>(parent_.size());
  std::vector<int> coordinate(n, -1);  // per root
  freeScale.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    if (freeIndex[i] == -2) continue;
    const Root r = find(i);
    if (fixed_[r.root]) {
      freeIndex[i] = -1;
      continue;
    }
    if (coordinate[r.root] < 0) coordinate[r.root] = freeSize++;
    freeIndex[i] = coordinate[r.root];
    freeScale[i] = r.weight;
  }
}

}  // namespace efgsim
