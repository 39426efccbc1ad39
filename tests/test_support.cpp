#include "tests/test_support.hpp"

#include <cmath>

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

}  // namespace efgsim::test
