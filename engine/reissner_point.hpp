#pragma once
// Eq. 41 and Eq. 39 at one point, the one place they are coded; used by integrateStrain
// (engine/reissner_beam.cpp) and the explicit step's staged force (engine/strain_force.cpp).
#include "engine/reissner_beam.hpp"

namespace efgsim {

// With p = cos phi0 + u', q = sin phi0 + v' and theta = phi0 + psi:
// eps = p cos theta + q sin theta - 1, gamma = q cos theta - p sin theta.
struct Eq41 {
  double c = 0.0, s = 0.0;  // cos theta, sin theta
  double eps = 0.0, gam = 0.0;
};
// c0, s0 = cos phi0, sin phi0; c, s = cos theta, sin theta (computed by the caller).
inline Eq41 eq41(double c0, double s0, double du, double dv, double c, double s) {
  const double p = c0 + du, q = s0 + dv;
  return {c, s, p * c + q * s - 1.0, q * c - p * s};
}

// Eq. 39 at a point: W = (N eps + Q gamma + EI kappa^2) / 2 with N = EA eps, Q = GA gamma, and
// g = dW/da from d eps/da = (c, s, gamma, 0), d gamma/da = (-s, c, -(1 + eps), 0).
inline double pointForce(const Section& sec, const Eq41& k, double kappa, double g[4]) {
  const double ne = sec.EA * k.eps, ng = sec.GA * k.gam;  // axial and shear force
  g[0] = ne * k.c - ng * k.s;
  g[1] = ne * k.s + ng * k.c;
  g[2] = ne * k.gam - ng * (1.0 + k.eps);
  g[3] = sec.EI * kappa;
  return 0.5 * (ne * k.eps + ng * k.gam + sec.EI * kappa * kappa);
}

}  // namespace efgsim
