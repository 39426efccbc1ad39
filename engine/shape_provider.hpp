#pragma once
// The interface between a beam and its interpolation: N(x) and N'(x) at a material coordinate.
// EFG (plain MLS), modified EFG and FEM all implement it; the beam model never asks which.
#include <cstddef>
#include <optional>
#include <vector>

namespace efgsim {

// Sparse values of all shape functions at one point: only nodes whose function is nonzero.
// Indices are ascending and unique. The vectors keep their capacity between evaluations, so a
// caller that reserves evaluationCapacity() once evaluates without allocating.
struct ShapeEval {
  std::vector<int> index;   // node indices
  std::vector<double> N;    // N_i(x) [-]
  std::vector<double> dN;   // dN_i/dx [1/length]
  std::vector<double> d2N;  // d2N_i/dx2 [1/length^2], filled by evaluateSecond only

  void clear() {
    index.clear();
    N.clear();
    dN.clear();
    d2N.clear();
  }
  void reserve(std::size_t n) {
    index.reserve(n);
    N.reserve(n);
    dN.reserve(n);
    d2N.reserve(n);
  }
  void push(int i, double n, double dn) {
    index.push_back(i);
    N.push_back(n);
    dN.push_back(dn);
  }
  void push(int i, double n, double dn, double d2n) {
    push(i, n, dn);
    d2N.push_back(d2n);
  }
  std::size_t size() const { return index.size(); }
};

class ShapeProvider {
 public:
  virtual ~ShapeProvider() = default;
  // Number of nodal parameters (the length of the vector N(x)).
  virtual int nodeCount() const = 0;
  // Material coordinate of node i [length].
  virtual double nodePosition(int i) const = 0;
  // The material coordinate at which parameter i is the physical value of the field, if it is
  // one (FEM nodes; the points a modified shape function was built for), else nullopt.
  virtual std::optional<double> physicalPoint(int i) const = 0;
  // The coordinate whose linear field value parameter i takes: its physical point if it has
  // one, else its node position (linear reproduction: sum_i N_i(x) parameterPoint(i) = x).
  double parameterPoint(int i) const {
    const auto p = physicalPoint(i);
    return p ? *p : nodePosition(i);
  }
  // Upper bound on the number of nonzero functions at any point.
  virtual std::size_t maxSupport() const = 0;
  // Entries a ShapeEval must have reserved for evaluate to allocate nothing: maxSupport(), or
  // more for a provider that evaluates another into the same ShapeEval first (modified EFG).
  virtual std::size_t evaluationCapacity() const { return maxSupport(); }
  // Values and first derivatives of all nonzero shape functions at x in [0, L].
  virtual void evaluate(double x, ShapeEval& out) const = 0;
  // The same with second derivatives in out.d2N (a sliding joint's velocity-quadratic terms
  // need the curvature of the rail's axis).
  virtual void evaluateSecond(double x, ShapeEval& out) const = 0;
  // Whether dN/dx is continuous over [0, L] (MLS with the quartic weight: yes; piecewise linear
  // FEM: no, it jumps at every node). A rail needs it: the sliding point's velocity (J3)
  // contains N'(s).
  virtual bool continuousDerivative() const = 0;
  // Short name for reports: "efg", "efg-modified", "fem". Not for decisions: ask a property.
  virtual const char* kind() const = 0;
};

}  // namespace efgsim
