#pragma once
// Rigid point masses on beams and gravity: the checks of their descriptions and what a Model
// keeps of them. A point mass sits at a point whose parameters are physical values (an end or
// an interior point of a modified-EFG beam, a FEM node), so that its kinetic energy
// 1/2 (m (u_t^2 + v_t^2) + J psi_t^2) at the point adds m to the u,u and v,v diagonal and J to
// the psi,psi diagonal of M_full (engine/mass_matrix.cpp), and its weight m g to the u, v
// rows of the gravity load (engine/loads.cpp).
#include <string>
#include <vector>

#include "engine/model_spec.hpp"

namespace efgsim {

class Model;

struct PointMass {
  std::string name;
  int beam = 0;
  double at = 0.0;  // material coordinate [length]
  int node = 0;     // the beam's node whose parameters are the physical values at `at`
  int full = 0;     // full index of its u parameter (v: full + 1, psi: full + 2)
  double m = 0.0;   // [mass]
  double J = 0.0;   // rotary inertia about the point [mass length^2]
  std::string key;
};

// Checks the masses and the gravity of a description before its beams are built (names,
// beams, values, where a mass may sit) and adds the interior points that need a physical node
// to `interior` (one list per beam). Throws ModelError naming the key at fault.
void checkMasses(const ModelSpec& spec, std::vector<std::vector<double>>& interior);
// The masses of a model whose beams are built.
std::vector<PointMass> buildMasses(const Model& model, const ModelSpec& spec);

}  // namespace efgsim
