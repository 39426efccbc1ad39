#pragma once
// The immutable model built once from a ModelSpec: beams with tabulated shape functions,
// essential boundary conditions in the form their method needs, and external loads.
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "engine/beam.hpp"
#include "engine/model_spec.hpp"

namespace efgsim {

// A linear constraint sum_k c_k d_k = 0 on the full parameter vector, for the penalty and
// Lagrange multiplier methods: the field component at a point, sum_j N_j(x) d_{3j+c} = 0.
struct ConstraintRow {
  std::vector<std::pair<int, double>> coeffs;  // (full parameter index, coefficient)
  BoundaryMethod method = BoundaryMethod::Penalty;
  double penalty = 0.0;                        // alpha [force/length], penalty method
  std::string key;                             // the support it comes from
};

class Model {
public:
  // Throws ModelError naming the scene key at fault.
  static Model build(const ModelSpec& spec);

  std::vector<Beam> beams;
  std::vector<LoadSpec> loads;
  std::vector<ConstraintRow> constraints;  // penalty and Lagrange rows
  SolverSpec solver;
  int fullSize = 0;             // number of parameters of all beams (3 per node)
  std::vector<int> freeIndex;   // full parameter -> free unknown, or -1 if fixed by elimination
  int freeSize = 0;             // number of free unknowns after elimination

  int lagrangeCount() const;
  int beamIndex(const std::string& name) const;  // -1 if absent
};

}  // namespace efgsim
