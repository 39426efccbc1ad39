#pragma once
// Static equilibrium f_int(d) = lambda f_ext with the boundary conditions of each beam's method:
// elimination (modified shape function, FEM), penalty, or Lagrange multipliers.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>

#include "engine/model.hpp"

namespace efgsim {

struct StaticResult {
  Eigen::VectorXd d;            // full parameter vector at equilibrium
  Eigen::VectorXd multipliers;  // Lagrange multipliers (reactions), if any
  bool converged = false;
  int loadStepsDone = 0;  // completed load steps
  int iterations = 0;     // Newton iterations in all
  // Last relative residual |r| / scale. Nonlinear: scale = max(|f_int|, lambda |f_ext|), the
  // physical forces (Newton's convergence measure). Linear: the largest force term summed,
  // penalty terms alpha |g| included (the measure of the round-off the solve leaves).
  double residual = 0.0;
  // eps (largest force term summed, penalty terms included) / scale: the relative residual
  // round-off allows. Newton also stops when its correction is below 1e-2 tolerance times the
  // largest parameter, which happens when the residual sits at this floor.
  double residualFloor = 0.0;
  // Stability of the equilibrium found (set when converged): the negative pivots of an LDL^T
  // factorisation of the tangent stiffness on the admissible variations, i.e. K on the free
  // parameters (penalty terms included), reduced to the null space of the Lagrange constraint
  // rows if there are any (the KKT matrix is indefinite by construction). By Sylvester's law
  // it is the number of negative eigenvalues: 0 stable, > 0 unstable (a buckled branch may
  // exist), -1 undetermined (a zero pivot: the tangent is singular, a critical point).
  int negativePivots = -1;
  std::string message;  // why it stopped, when it did not converge
};

// Linear (model.solver.linear): one solve of K0 d = f. Nonlinear: Newton's method with
// model.solver.loadSteps equal load increments; stops at the first load step that does not
// converge within maxIterations and says which, with the residual.
StaticResult solveStatic(const Model& model);

// The tangent at d on the free parameters: K = d2(Pi_s + penalty energy)/dd2 (Eq. 39) and G,
// the Lagrange constraint rows (none without multipliers). The static Jacobian is
// [K G^T; G 0]; it does not depend on the multipliers or the load factor (dead loads).
struct StaticTangent {
  Eigen::SparseMatrix<double> K, G;
};
StaticTangent staticTangent(const Model& model, const Eigen::VectorXd& d);

}  // namespace efgsim
