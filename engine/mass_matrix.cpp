#include "engine/mass_matrix.hpp"

#include <vector>

namespace efgsim {

Eigen::SparseMatrix<double> massMatrix(const Model& model) {
  std::vector<Eigen::Triplet<double>> trip;
  for (const Beam& b : model.beams) {
    const ShapeTable& t = *b.bending;
    for (int g = 0; g < t.points(); ++g)
      for (int k = t.start[g]; k < t.start[g + 1]; ++k)
        for (int l = t.start[g]; l < t.start[g + 1]; ++l) {
          const double nn = t.weight[g] * t.N[k] * t.N[l];
          const int i = b.offset + 3 * t.index[k], j = b.offset + 3 * t.index[l];
          trip.emplace_back(i, j, b.rhoA * nn);
          trip.emplace_back(i + 1, j + 1, b.rhoA * nn);
          trip.emplace_back(i + 2, j + 2, b.rhoI * nn);
        }
  }
  // Point masses: 1/2 (m (u_t^2 + v_t^2) + J psi_t^2) at a physical node (engine/point_mass.hpp).
  for (const PointMass& p : model.masses) {
    trip.emplace_back(p.full, p.full, p.m);
    trip.emplace_back(p.full + 1, p.full + 1, p.m);
    if (p.J > 0.0) trip.emplace_back(p.full + 2, p.full + 2, p.J);
  }
  Eigen::SparseMatrix<double> M(model.fullSize, model.fullSize);
  M.setFromTriplets(trip.begin(), trip.end());
  return M;
}

}  // namespace efgsim
