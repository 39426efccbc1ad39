#pragma once
// Static equilibrium f_int(d) = lambda f_ext with the boundary conditions of each beam's method:
// elimination (modified shape function, FEM), penalty, or Lagrange multipliers.
#include <Eigen/Core>
#include <string>

#include "engine/model.hpp"

namespace efgsim {

struct StaticResult {
  Eigen::VectorXd d;            // full parameter vector at equilibrium
  Eigen::VectorXd multipliers;  // Lagrange multipliers (reactions), if any
  bool converged = false;
  int loadStepsDone = 0;        // completed load steps
  int iterations = 0;           // Newton iterations in all
  double residual = 0.0;        // last relative residual
  std::string message;          // why it stopped, when it did not converge
};

// Linear (model.solver.linear): one solve of K0 d = f. Nonlinear: Newton's method with
// model.solver.loadSteps equal load increments; stops at the first load step that does not
// converge within maxIterations and says which, with the residual.
StaticResult solveStatic(const Model& model);

}  // namespace efgsim
