#pragma once
// The strain energy of all beams (Eq. 39), the internal force vector and the tangent stiffness
// on the full parameter vector.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "engine/model.hpp"
#include "engine/strain_force.hpp"

namespace efgsim {

// Returns Pi_s(d). Adds the internal force dPi/dd to *f and the tangent d2Pi/dd2 (as triplets
// in full numbering) to *K when given. `linear` uses the linearised beam.
double strainEnergy(const Model& model, const Eigen::VectorXd& d, bool linear, Eigen::VectorXd* f,
                    std::vector<Eigen::Triplet<double>>* K);

// The explicit step's force path, allocation-free: adds f_int = dPi_s/dd of the geometrically
// exact beams (not the linearised ones) to *f through strainForce (engine/strain_force.hpp) and
// returns Pi_s (f null: the energy alone); the same as strainEnergy to round-off. `ws` from
// reserveStrain(model).
double internalForce(const Model& model, const Eigen::VectorXd& d, Eigen::VectorXd* f,
                     StrainWorkspace& ws);
StrainWorkspace reserveStrain(const Model& model);

// The tangent d2Pi/dd2 alone, added to the dense full x full K (each beam's block).
void strainTangent(const Model& model, const Eigen::VectorXd& d, bool linear, Eigen::MatrixXd& K);

}  // namespace efgsim
