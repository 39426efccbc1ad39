#pragma once
// Stability of a static equilibrium from the inertia of its tangent stiffness: the equilibrium
// is stable (a strict local minimum of the potential) when the tangent is positive definite on
// the admissible variations, and the number of its negative eigenvalues counts the directions
// in which the potential falls (1 just past a simple buckling load).
#include <Eigen/SparseCore>

namespace efgsim {

// The number of negative eigenvalues of K restricted to the null space of the constraint rows G
// (n x n and m x n; m = 0: all of K), counted as the negative pivots of a sparse LDL^T
// factorisation of Z^T K Z, Z a basis of null(G) (Sylvester's law of inertia: any basis and any
// symmetric ordering give the same count). Returns -1 when a pivot is zero or not finite (a
// singular tangent: a critical point, whose stability the count cannot tell).
int negativePivots(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& G);

// A sparse basis Z (n x (n - rank G)) of null(G): Gauss-Jordan elimination of the constraint
// rows with complete pivoting makes one parameter per independent row dependent,
// d_P = -C d_F, so Z = [-C; I] up to the order of rows. Rows of G that depend on others (to
// 1e-12 of its largest entry) are dropped.
Eigen::SparseMatrix<double> nullSpaceBasis(const Eigen::SparseMatrix<double>& G, int n);

}  // namespace efgsim
