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

  // The same rows as windows of `width` consecutive nodes, for loops without indirection that
  // vectorize (engine/strain_force.hpp): point g's window is nodes first[g] .. first[g] + width
  // - 1, with zeros for the nodes of the window outside its support (entries that are exact
  // zeros are not part of it). `nodes`: the largest node index + 1 of a nonzero entry, so that
  // every window lies in [0, nodes).
  int width = 0;
  int nodes = 0;
  std::vector<int> first;
  std::vector<double> Nw, dNw;  // points x width, row-major [-], [1/length]

  int points() const { return static_cast<int>(x.size()); }

  // cells: increasing cell boundaries covering [0, L]; gauss: points per cell (1..7).
  static ShapeTable build(const ShapeProvider& shape, const std::vector<double>& cells, int gauss);
  // Fills width, nodes, first, Nw and dNw from the compressed rows.
  void buildWindows();
};

}  // namespace efgsim
