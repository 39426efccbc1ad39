#pragma once
// Helpers shared by the tests: scene paths, small models built in code.
#include <string>

#include "engine/model.hpp"
#include "engine/model_spec.hpp"

namespace efgsim::test {

std::string scenepath(const std::string& name);  // scenes/<name>

// A straight beam from (0,0) at angle `angle` of length L with regular nodes and cells.
BeamSpec straightBeam(const std::string& name, double L, double angle, int nodes,
                      ShapeMethod method, double supportFactor, Section section);

// The linear stiffness K0 (Eq. 39 linearised at the reference state) on the free unknowns,
// dense (for eigenvalue checks against the model's own matrices).
Eigen::MatrixXd freeStiffness(const Model& m);

// Dense eigenproblems for the tests' references, compiled once here: Eigen's eigen solvers are
// the slowest templates of the suite to compile (8-11 s of the compiler for each file that
// instantiated them). Eigenvalues ascending; the vectors of (K, M) are M-orthonormal.
struct Modes {
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
};
Modes generalizedModes(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M);  // K x = l M x
Eigen::VectorXd generalizedEigenvalues(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M);
Eigen::VectorXd symmetricEigenvalues(const Eigen::MatrixXd& A);
double spectralRadius(const Eigen::MatrixXd& A);  // max |lambda| of a general square matrix

// Regularly spaced points 0..L.
std::vector<double> regularPoints(int n, double L);

}  // namespace efgsim::test
