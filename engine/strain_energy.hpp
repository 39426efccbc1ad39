#pragma once
// The strain energy of all beams (Eq. 39), the internal force vector and the tangent stiffness
// on the full parameter vector.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "engine/model.hpp"

namespace efgsim {

// Returns Pi_s(d). Adds the internal force dPi/dd to *f and the tangent d2Pi/dd2 (as triplets
// in full numbering) to *K when given. `linear` uses the linearised beam.
double strainEnergy(const Model& model, const Eigen::VectorXd& d, bool linear, Eigen::VectorXd* f,
                    std::vector<Eigen::Triplet<double>>* K);

// The tangent d2Pi/dd2 alone, added to the dense full x full K (each beam's block).
void strainTangent(const Model& model, const Eigen::VectorXd& d, bool linear, Eigen::MatrixXd& K);

}  // namespace efgsim
