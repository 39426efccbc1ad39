#pragma once
// The linear part of the elimination map, d = P q (docs/architecture.md): which full parameters
// are one and the same unknown. Supports fix parameters (d_i = 0); pins and welds identify a
// point's parameter on one beam with the same point's parameter on another (d_a = d_b); a
// roller along c = (c_x, c_y) ties a point's u and v (d_u c_y = d_v c_x). Every such relation
// is d_a = r d_b, so the parameters fall into classes whose members are multiples of one
// generalized coordinate: d_i = w_i q_k. A weighted union-find keeps them; a relation between
// two members of the same class (or two fixed classes) adds nothing and is refused as redundant.
#include <vector>

namespace efgsim {

class ParameterClasses {
 public:
  explicit ParameterClasses(int fullSize);

  void fix(int i);  // d_i = 0
  bool fixed(int i) const;
  // The class of i has other members (it is tied to another parameter).
  bool tied(int i) const;

  enum class Join {
    Joined,       // a new relation: one unknown fewer
    Redundant,    // already implied by the relations so far (or both sides already fixed)
    Contradicts,  // d_a = r d_b and d_a = r' d_b with r != r': it would fix both
  };
  // d_a = ratio * d_b (ratio != 0).
  Join join(int a, int b, double ratio);

  // Numbers the classes in the order of their first free member: freeIndex[i] = k and
  // freeScale[i] = w_i for d_i = w_i q_k; fixed parameters get -1 (and weight 0); those already
  // marked -2 (dependent, given by a translational joint) keep it. Without relations this is
  // the natural numbering of the free parameters.
  void number(std::vector<int>& freeIndex, std::vector<double>& freeScale, int& freeSize) const;

 private:
  struct Root {
    int root;
    double weight;  // d_i = weight * d_root
  };
  Root find(int i) const;
  std::vector<int> parent_;
  std::vector<double> weight_;  // d_i = weight_[i] * d_parent
  std::vector<char> fixed_;     // per root
  std::vector<int> members_;    // per root
};

}  // namespace efgsim
