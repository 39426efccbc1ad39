#pragma once
// Shape functions tabulated once at the Gauss points of the background cells (compressed rows),
// so that energy, force and mass integrals never re-evaluate N(x) during a solve or a step.
#include <vector>

#include "engine/shape_provider.hpp"

namespace efgsim {

struct ShapeTable {
  std::vector<double> x;       // quadrature point, material coordinate [length]
  std::vector<double> weight;  // Gauss weight times cell half-length [length]
  std::vector<int> start;      // row offsets into index/N/dN, size points + 1
  std::vector<int> index;      // node indices
  std::vector<double> N;       // N_i at the point [-]
  std::vector<double> dN;      // dN_i/dx at the point [1/length]

  int points() const { return static_cast<int>(x.size()); }

  // cells: increasing cell boundaries covering [0, L]; gauss: points per cell (1..7).
  static ShapeTable build(const ShapeProvider& shape, const std::vector<double>& cells, int gauss);
};

}  // namespace efgsim
