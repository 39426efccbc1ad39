#pragma once
// The internal force of Eq. 39 for the explicit step, in stages over whole arrays (issue 20):
// the parameters split by kind into node arrays, the local variables a = B d at every Gauss
// point (windows of consecutive nodes, ShapeTable::width), the rotations' sin and cos of all
// points at once (engine/sincos.hpp), then the point forces spread back. The same integral as
// integrateStrain (engine/reissner_beam.hpp) in another order of operations: they agree to
// round-off (tests/reissner_beam_test.cpp).
#include <vector>

#include "engine/beam.hpp"
#include "engine/reissner_beam.hpp"
#include "engine/shape_table.hpp"

namespace efgsim {

// Scratch arrays of strainForce, sized once for the largest table (no allocation in a step).
struct StrainWorkspace {
  std::vector<double> u, v, psi;      // the beam's parameters by kind, per node
  std::vector<double> fu, fv, fpsi;   // the force on them, per node
  std::vector<double> a;              // (u', v', psi, psi') per Gauss point
  std::vector<double> theta, sn, cs;  // phi0 + psi, its sin and cos, per Gauss point
  void reserve(int nodes, int points);
};

// Adds f_int = dPi_s/dd of one table to f (3 per node, beam-local numbering: u_0, v_0, psi_0,
// u_1, ...) and returns Pi_s (f null: the energy alone); d as for integrateStrain. `s` the
// rigidities this table integrates (all three, or those of the axial and shear terms or of bending
// alone), `beam` gives phi0 and its cosine and sine. Geometrically exact beam only (the linearised
// one and tangents go through integrateStrain). `ws` reserved for at least the table's nodes and
// points.
double strainForce(const Section& s, const Beam& beam, const ShapeTable& table, const double* d,
                   double* f, StrainWorkspace& ws);

}  // namespace efgsim
