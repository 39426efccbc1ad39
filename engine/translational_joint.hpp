#pragma once
// The translational joint as one part of the elimination map d = d(q) (paper Eq. 26, 31-32):
// the slider point's (u_k, v_k) on beam M are not coordinates but the position of the point
// s = x_B^N + xi on the deformed rail N. This file holds what the joint adds to the equations
// of motion: its rows of d(q), of J = dd/dq and of Jdot qdot, and its low-rank part of
// M(q) = J' M_full J (docs/joint-dynamics.md, J1-J6). A joint kind that eliminates other
// parameters (a revolute or rigid joint: a point's u, v, or u, v, psi, given by another beam's
// field) implements the same operations in a file beside this one; the Dynamics calls them in
// order for every joint, so that the kinds compose into one map q -> d.
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "engine/banded_ldlt.hpp"
#include "engine/model.hpp"

namespace efgsim {

// The rail's shape functions at the slider point, and the rail axis's tangent and curvature
// there: r_N'(s) = e_N + sum N_i' d_i, r_N''(s) = sum N_i'' d_i (global components).
// Filled by TranslationalJoint::expand; the rest of an evaluation reads it.
struct JointKinematics {
  ShapeEval rail;
  double s = 0.0;  // x_B^N + xi [length]
  Eigen::Vector2d tangent = Eigen::Vector2d::Zero();
  Eigen::Vector2d curvature = Eigen::Vector2d::Zero();
  // Filled by TranslationalJoint::fillColumns (J6): the nonzeros of g_x (c = 0) and g_y
  // (c = 1) as generalized coordinate and value, xi first; and N*_i(s) for the rail's nodes
  // i in [weightsFirst, weightsFirst + weightsCount) (zero between the support's nodes).
  std::vector<int> gIndex[2];
  std::vector<double> gValue[2];
  Eigen::VectorXd weights;
  int weightsFirst = 0, weightsCount = 0;
};

class TranslationalJoint {
 public:
  // Woodbury columns of the mass update (J6): c_x, c_y, g_x, g_y, e_xi.
  static constexpr int kRank = 5;
  static constexpr int kFirstG = 2;  // g_x, g_y are columns kFirstG, kFirstG + 1; the rest constant

  // `model` must outlive the joint (the Dynamics holding both shares its ownership).
  // mass0: the constant part of M on the generalized coordinates, whose block holding the
  // rail is the only one a Woodbury column of this joint needs solved.
  TranslationalJoint(const Model& model, int index, const Eigen::SparseMatrix<double>& fullMass,
                     const Eigen::SparseMatrix<double>& mass0);

  const Joint& spec() const { return model_->joints[index_]; }
  int xi() const { return spec().xi; }  // index of xi among the generalized coordinates
  // mu, added to M0 on the xi diagonal so that it is invertible (removed again in J6).
  double mu() const { return mu_; }
  JointKinematics kinematics() const;  // with its storage reserved

  // J1/J2: the slider rows of d(q); the other rows of `full` must already hold P q.
  void expand(const Eigen::VectorXd& q, Eigen::VectorXd& full, JointKinematics& jk) const;
  // J3: the slider rows of ddot = J qdot; needs expand() first.
  void expandVelocity(const Eigen::VectorXd& qdot, Eigen::VectorXd& fullVel,
                      const JointKinematics& jk) const;
  // J3 transposed: Q += the slider rows' part of J' F.
  void applyJT(const Eigen::VectorXd& F, Eigen::VectorXd& Q, const JointKinematics& jk) const;
  // J4/J5: y -= M_full Jdot qdot (the velocity-quadratic force), fullVel = J qdot.
  void subtractJdotForce(double xiDot, const Eigen::VectorXd& fullVel, const JointKinematics& jk,
                         Eigen::VectorXd& y) const;

  // J6: the constant columns c_x, c_y, e_xi into this joint's kRank columns of U.
  void constantColumns(Eigen::Ref<Eigen::MatrixXd> U) const;
  // J6: M0^-1 of each rail parameter's unit vector on the rail's block, kept where it is
  // small (the block's size times twice the rail's nodes at most kRailInverseLimit doubles):
  // then fillColumns gathers Z's g columns from it instead of solving. Call once, after M0 is
  // factored.
  static constexpr long kRailInverseLimit = 1L << 18;  // 2 MiB
  void keepRailInverse(const BandedLdlt& m0);
  // J6: the q-dependent columns g_x, g_y into U and Z = M0^-1 U (rail block and xi only).
  void fillColumns(JointKinematics& jk, const BandedLdlt& m0, Eigen::Ref<Eigen::MatrixXd> U,
                   Eigen::Ref<Eigen::MatrixXd> Z) const;
  // g_c' x for the q-dependent column g_c (c = 0: x, 1: y) that fillColumns wrote into U, from
  // its few nonzeros (xi and the rail's parameters at s) instead of a whole column.
  double gDot(const JointKinematics& jk, int c, const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // J6: adds S^-1 to this joint's diagonal block of the capacitance U' Z.
  void addInverseS(Eigen::Ref<Eigen::MatrixXd> C) const;
  // J6: S itself (the dense M(q) of tests and diagnostics).
  Eigen::Matrix<double, kRank, kRank> S() const;

  // |r_M(x_B^M) - r_N(x_B^N + xi)|, the residual of Eq. 26 [length]; `full` = d(q).
  double residual(const Eigen::VectorXd& q, const Eigen::VectorXd& full) const;

 private:
  const Model* model_;
  int index_;
  std::vector<std::pair<int, double>> colU_, colV_;  // M_full(:, u_k), M_full(:, v_k)
  Eigen::Matrix2d mkk_ = Eigen::Matrix2d::Zero();    // M_full at (u_k, v_k) x (u_k, v_k)
  double mu_ = 1.0;
  Eigen::Vector2d X0_ = Eigen::Vector2d::Zero();  // reference position of the slider point
  Eigen::Vector2d railStart_ = Eigen::Vector2d::Zero(), railAxis_ = Eigen::Vector2d::Zero();
  // The block of M0 that holds the rail's free parameters: the rail alone, or with the beams
  // pinned to it (no coupling between [railLo_, railHi_) and the other coordinates).
  int railLo_ = 0, railHi_ = 0;
  // railInverse_[c] column i: M0^-1 e_f on [railLo_, railHi_) for f the generalized
  // coordinate of rail node i's u (c = 0) or v (c = 1), times its freeScale; zero where that
  // parameter is not free. Empty where the rail is too long to keep it (kRailInverseLimit).
  Eigen::MatrixXd railInverse_[2];
};

// Shape functions of a rail at s; beyond the rail's ends they are continued linearly (C1),
// which only matters while an end stop is compressed.
void railShape(const Beam& rail, double s, ShapeEval& e);

}  // namespace efgsim
