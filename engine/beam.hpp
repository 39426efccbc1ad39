#pragma once
// One discretised beam of a Model: geometry, section, its shape provider and the tables of N,
// N' at its Gauss points. Parameters are numbered (u, v, psi) per node from `offset`.
#include <Eigen/Core>
#include <memory>
#include <string>

#include "engine/model_spec.hpp"
#include "engine/shape_provider.hpp"
#include "engine/shape_table.hpp"

namespace efgsim {

// Largest support radius as a multiple of the beam length.
inline constexpr double kMaxSupportRatio = 4.0;
// Largest number of tangent stiffness entries a scene may need (about 3 GB).
inline constexpr double kMaxTangentEntries = 2e8;

struct Beam {
  std::string name;
  Eigen::Vector2d start;          // undeformed start point [length]
  double length = 0.0;            // undeformed length L [length]
  double phi0 = 0.0;              // initial angle of the axis to the X axis [rad]
  double cos0 = 1.0, sin0 = 0.0;  // cos phi0, sin phi0 [-]
  Section section;
  double rhoA = 0.0;  // [mass/length]
  double rhoI = 0.0;  // [mass length]
  BoundaryMethod boundary = BoundaryMethod::Modified;
  double penalty = 0.0;  // penalty factor alpha [force/length], penalty method only
  std::shared_ptr<const ShapeProvider> shape;
  std::shared_ptr<const ShapeTable> membrane;  // axial and shear terms of Eq. 39
  std::shared_ptr<const ShapeTable> bending;   // bending term of Eq. 39, loads
  int offset = 0;  // index of this beam's first parameter in the full vector

  int nodes() const { return shape->nodeCount(); }
  int params() const { return 3 * nodes(); }
  // The node whose parameters are the physical values at x (to 1e-12 L), or -1.
  int physicalNode(double x) const;
  // Undeformed position of material coordinate x [length].
  Eigen::Vector2d reference(double x) const {
    return start + x * Eigen::Vector2d(std::cos(phi0), std::sin(phi0));
  }
};

// Builds a beam from its description; throws ModelError naming the key at fault.
// physicalPoints: interior material coordinates that need physical values (supports, joints).
Beam buildBeam(const BeamSpec& spec, const std::vector<double>& physicalPoints);

// Field values (u, v, psi) of a beam at material coordinate x, from its parameters.
Eigen::Vector3d fieldAt(const Beam& beam, const Eigen::Ref<const Eigen::VectorXd>& full, double x);

// The strains of Eq. 41 (eps, gamma, kappa) of a beam at material coordinate x in [0, L], from
// its parameters: a = (u', v', psi, psi') by the shape functions at x, then reissnerStrains.
Strains strainsAt(const Beam& beam, const Eigen::Ref<const Eigen::VectorXd>& full, double x);

}  // namespace efgsim
