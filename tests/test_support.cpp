#include "tests/test_support.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>

#include "engine/strain_energy.hpp"

namespace efgsim::test {

std::string scenepath(const std::string& name) {
  return std::string(EFGSIM_SOURCE_DIR) + "/scenes/" + name;
}

std::vector<double> regularPoints(int n, double L) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = L * i / (n - 1);
  return x;
}

BeamSpec straightBeam(const std::string& name, double L, double angle, int nodes,
                      ShapeMethod method, double supportFactor, Section section) {
  BeamSpec b;
  b.name = name;
  b.start = {0.0, 0.0};
  b.end = {L * std::cos(angle), L * std::sin(angle)};
  b.section = section;
  b.disc.method = method;
  b.disc.nodes = regularPoints(nodes, L);
  b.disc.cells = regularPoints(nodes, L);
  b.disc.support = supportFactor * L / (nodes - 1);
  b.disc.gauss = 3;
  return b;
}

Eigen::MatrixXd freeStiffness(const Model& m) {
  std::vector<Eigen::Triplet<double>> trip;
  strainEnergy(m, Eigen::VectorXd::Zero(m.fullSize), true, nullptr, &trip);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(m.freeSize, m.freeSize);
  for (const auto& t : trip) {
    const int i = m.freeIndex[t.row()], j = m.freeIndex[t.col()];
    if (i >= 0 && j >= 0) K(i, j) += t.value();
  }
  return K;
}

Modes generalizedModes(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(K, M);
  return {eig.eigenvalues(), eig.eigenvectors()};
}

Eigen::VectorXd generalizedEigenvalues(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
  return Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(K, M, Eigen::EigenvaluesOnly)
      .eigenvalues();
}

Eigen::VectorXd symmetricEigenvalues(const Eigen::MatrixXd& A) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A, Eigen::EigenvaluesOnly).eigenvalues();
}

double spectralRadius(const Eigen::MatrixXd& A) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace efgsim::test
