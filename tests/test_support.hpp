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

// Regularly spaced points 0..L.
std::vector<double> regularPoints(int n, double L);

}  // namespace efgsim::test
