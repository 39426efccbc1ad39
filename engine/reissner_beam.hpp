#pragma once
// The geometrically exact planar Timoshenko (Reissner) beam, total Lagrangian, displacements in
// the fixed global basis (paper Eq. 39, 41). Per node the parameters are (u, v, psi): global X
// and Y displacement [length] and the rotation of the cross-section from its initial angle
// phi0 [rad]; the section angle is theta = phi0 + psi (the phi of Eq. 41).
#include <Eigen/Core>
#include <functional>

#include "engine/shape_table.hpp"

namespace efgsim {

struct Section {
  double EA = 0.0;  // stretch rigidity EA [force]
  double GA = 0.0;  // shear rigidity G A_s [force]
  double EI = 0.0;  // bending rigidity EI [force length^2]
};

// Local kinematic variables at a point, a = (u', v', psi, psi').
using LocalVars = Eigen::Vector4d;

struct Strains {
  double eps = 0.0;    // axial strain [-]
  double gamma = 0.0;  // shear strain [-]
  double kappa = 0.0;  // curvature [1/length]
};

// Eq. 41 with theta = phi0 + psi:
//   eps = (u' + cos phi0) cos theta + (v' + sin phi0) sin theta - 1
//   gamma = (v' + sin phi0) cos theta - (u' + cos phi0) sin theta,  kappa = psi'.
Strains reissnerStrains(double phi0, const LocalVars& a);

// Strain energy density W = EA/2 eps^2 + GA/2 gamma^2 + EI/2 kappa^2 (Eq. 39) [force], its
// gradient g = dW/da and Hessian H = d2W/da2. With `linear`, the quadratic expansion about the
// undeformed state is used instead (the linearised Timoshenko beam): g = H0 a, H = H0.
struct PointResponse {
  double W = 0.0;
  Eigen::Vector4d g = Eigen::Vector4d::Zero();
  Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
};
// `hessian` = false skips H (the force-only path of explicit dynamics).
PointResponse reissnerPoint(const Section& s, double phi0, const LocalVars& a, bool linear,
                            bool hessian = true);

// Receives one entry of a tangent matrix in beam-local parameter numbering (3 per node).
using MatrixSink = std::function<void(int row, int col, double value)>;

// Integrates Eq. 39 over one table with the given rigidities. d: the beam's parameters
// (u_0, v_0, psi_0, u_1, ...). Energy is returned; f (size of d, may be null) and K (may be null)
// are added to.
double integrateStrain(const Section& s, double phi0, const ShapeTable& table,
                       const Eigen::Ref<const Eigen::VectorXd>& d, bool linear, double* f,
                       const MatrixSink* K);
// The tangent alone, added to the dense beam-local block K (params x params): what an
// implicit step assembles, without a call per entry.
void integrateTangent(const Section& s, double phi0, const ShapeTable& table,
                      const Eigen::Ref<const Eigen::VectorXd>& d, bool linear,
                      Eigen::Ref<Eigen::MatrixXd> K);

}  // namespace efgsim
