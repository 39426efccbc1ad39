#pragma once
// The consistent mass matrix of Eq. 38: T = 1/2 integral (A_rho (u_t^2 + v_t^2) + I_rho phi_t^2) dx
// gives M_{(3i+c)(3j+c)} = integral rho_c N_i N_j dx with rho = (A_rho, A_rho, I_rho).
#include <Eigen/SparseCore>

#include "engine/model.hpp"

namespace efgsim {

// On the full parameter vector, integrated with each beam's bending (full) Gauss rule, plus
// each point mass's m (u, v) and J (psi) on the diagonal at its physical node.
Eigen::SparseMatrix<double> massMatrix(const Model& model);

}  // namespace efgsim
