#pragma once
// The translational joint as one part of the elimination map d = d(q) (paper Eq. 26, 31-32):
// the slider point's (u_k, v_k) on beam M are not coordinates but the position of the point
// s = x_B^N + xi on the deformed rail N. This file holds what the joint adds to the equations
// of motion: its rows of d(q), of J = dd/dq and of Jdot qdot, and its low-rank part of
// M(q) = J' M_full J (docs/joint-dynamics.md, J1-J7). A joint kind that eliminates other
// parameters (a revolute or rigid joint: a point's u, v, or u, v, psi, given by another beam's
// field) implements the same operations in a file beside this one; the Dynamics calls them in
// order for every joint, so that the kinds compose into one map q -> d.
#include <Eigen/Core>
#include <Eigen/SparseCore>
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
  // Filled by TranslationalJoint::fillSolve (J7): the rail's entries of g_x (c = 0) and g_y
  // (c = 1) as generalized coordinate and value N*_i(s) times the parameter's scale; and the
  // weights n_c N*_i(s) of w's rail part, interleaved (2 i + c) for the rail's nodes i from
  // weightsFirst (zero between the support's nodes).
  std::vector<int> gIndex[2];
  std::vector<double> gValue[2];
  Eigen::VectorXd weights;
  int weightsFirst = 0, weightsCount = 0;
  // J7 at this q: a = m t, tau = t' m t [mass], the rail's normal n = (-t_y, t_x),
  // p = m^-1 n [1/mass], beta = det(m) / tau [mass].
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), n = Eigen::Vector2d::Zero();
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double tau = 1.0, beta = 1.0;
};

class TranslationalJoint {
 public:
  // Columns of the dense form of the mass update (J6): c_x, c_y, g_x, g_y, e_xi.
  static constexpr int kRank = 5;
  static constexpr int kFirstG = 2;  // g_x, g_y are columns kFirstG, kFirstG + 1; the rest constant

  // `model` must outlive the joint (the Dynamics holding both shares its ownership).
  TranslationalJoint(const Model& model, int index, const Eigen::SparseMatrix<double>& fullMass);

  const Joint& spec() const { return model_->joints[index_]; }
  int xi() const { return spec().xi; }  // index of xi among the generalized coordinates
  // mu, added to M0 on the xi diagonal so that it is invertible (removed again in J6; in M1,
  // J7, it stands alone on xi's diagonal, where the solve's right-hand side is zero).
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
  // J6: the q-dependent columns g_x, g_y into U (the dense M(q) of the implicit step, of
  // massTimes and of tests); needs expand() first.
  void fillColumns(const JointKinematics& jk, Eigen::Ref<Eigen::MatrixXd> U) const;
  // J6: S itself.
  Eigen::Matrix<double, kRank, kRank> S() const;

  // J7: the entries of -c m^-1 c' (c = P' M_full E_k), which turn M0 into M1, the constant
  // part of M(q) = M1 + h m h'.
  void addCondensation(std::vector<Eigen::Triplet<double>>& entries) const;
  // J7: the block of M1 (mass1, factored in m1) that holds the rail, the only one the joint's
  // rank-one column needs solved; M1^-1 c; and M1^-1 of each rail parameter's unit vector on
  // that block, kept where it is small (the block's size times twice the rail's nodes at most
  // kRailInverseLimit doubles): then fillSolve gathers z from it instead of solving. Call once.
  static constexpr long kRailInverseLimit = 1L << 18;  // 2 MiB
  void prepareSolve(const Eigen::SparseMatrix<double>& mass1, const BandedLdlt& m1);
  // J7: the sparse g and the scalars of jk at this q, and z = M1^-1 w, w = h_r n (the rank-one
  // column of the Schur complement of xi); needs expand() first.
  void fillSolve(JointKinematics& jk, const BandedLdlt& m1, Eigen::Ref<Eigen::VectorXd> z) const;
  // J7: w' x from w's few nonzeros (the rail's entries at s and c's).
  double wDot(const JointKinematics& jk, const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // J7, before the solve with M1: returns b_xi, sets x_xi = 0 and x_r -= h_r a b_xi / tau.
  double eliminateXi(const JointKinematics& jk, Eigen::Ref<Eigen::VectorXd> x) const;
  // J7, after it: x_xi = (b_xi - a' h_r' x_r) / tau.
  void recoverXi(const JointKinematics& jk, double bXi, Eigen::Ref<Eigen::VectorXd> x) const;

  // |r_M(x_B^M) - r_N(x_B^N + xi)|, the residual of Eq. 26 [length]; `full` = d(q).
  double residual(const Eigen::VectorXd& q, const Eigen::VectorXd& full) const;

 private:
  const Model* model_;
  int index_;
  std::vector<std::pair<int, double>> colU_, colV_;  // M_full(:, u_k), M_full(:, v_k)
  Eigen::Matrix2d mkk_ = Eigen::Matrix2d::Zero();    // m = M_full at (u_k, v_k) [mass]
  Eigen::Matrix2d mInv_ = Eigen::Matrix2d::Zero();   // m^-1 [1/mass]
  double detM_ = 1.0;                                // det m [mass^2]
  double mu_ = 1.0;
  // The nonzeros of c = P' M_full E_k: generalized coordinate, c_x and c_y there [mass].
  struct CEntry {
    int row = 0;
    double cx = 0.0, cy = 0.0;
  };
  std::vector<CEntry> c_;
  Eigen::MatrixXd cInverse_;  // M1^-1 c (n x 2) [1]
  // (g_r gamma + c kappa)' x from the nonzeros of g_r (the rail's rows of g_x, g_y at s) and
  // of c, and x -= s (g_r gamma + c kappa): J7 needs w = h_r n = g_r n + c p and
  // h_r a = g_r a + c t (h_r = g_r + c m^-1).
  double hDot(const JointKinematics& jk, const Eigen::Vector2d& gamma, const Eigen::Vector2d& kappa,
              const Eigen::Ref<const Eigen::VectorXd>& x) const;
  void hSubtract(const JointKinematics& jk, double s, const Eigen::Vector2d& gamma,
                 const Eigen::Vector2d& kappa, Eigen::Ref<Eigen::VectorXd> x) const;
  Eigen::Vector2d X0_ = Eigen::Vector2d::Zero();  // reference position of the slider point
  Eigen::Vector2d railStart_ = Eigen::Vector2d::Zero(), railAxis_ = Eigen::Vector2d::Zero();
  // The block of M1 that holds the rail's free parameters: the rail alone, or with the beams
  // pinned to it (no coupling between [railLo_, railHi_) and the other coordinates).
  int railLo_ = 0, railHi_ = 0;
  // railInverse_ column 2 i + c: M1^-1 e_f on [railLo_, railHi_) for f the generalized
  // coordinate of rail node i's u (c = 0) or v (c = 1), times its freeScale; zero where that
  // parameter is not free. Empty where the rail is too long to keep it (kRailInverseLimit).
  Eigen::MatrixXd railInverse_;
};

// Shape functions of a rail at s; beyond the rail's ends they are continued linearly (C1),
// which only matters while an end stop is compressed.
void railShape(const Beam& rail, double s, ShapeEval& e);

}  // namespace efgsim
