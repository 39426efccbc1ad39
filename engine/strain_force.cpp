#include "engine/strain_force.hpp"

#include <algorithm>
#include <cmath>

#include "engine/reissner_point.hpp"
#include "engine/sincos.hpp"

namespace efgsim {

void StrainWorkspace::reserve(int nodes, int points) {
  const auto n = static_cast<std::size_t>(std::max<int>(nodes, static_cast<int>(u.size())));
  const auto p = static_cast<std::size_t>(std::max<int>(points, static_cast<int>(theta.size())));
  for (std::vector<double>* x : {&u, &v, &psi, &fu, &fv, &fpsi}) x->resize(n);
  a.resize(4 * p);
  for (std::vector<double>* x : {&theta, &sn, &cs}) x->resize(p);
}

namespace {

// Each stage is a template on the window's width: FW > 0 is t.width known at compile time
// (the common supports, dispatched in strainForce), so that the loops over a window are
// unrolled; FW = 0 reads it at run time. The same operations in the same order either way.

// Stage 2: a = B d at every point (Eq. 41's u', v', psi, psi') and theta = phi0 + psi.
template <int FW>
void localVariables(const ShapeTable& t, double phi0, StrainWorkspace& ws) {
  const int W = FW > 0 ? FW : t.width;
  for (int g = 0; g < t.points(); ++g) {
    const double* N = t.Nw.data() + static_cast<std::ptrdiff_t>(g) * W;
    const double* dN = t.dNw.data() + static_cast<std::ptrdiff_t>(g) * W;
    const int o = t.first[g];
    const double *u = ws.u.data() + o, *v = ws.v.data() + o, *p = ws.psi.data() + o;
    double a0 = 0.0, a1 = 0.0, a2 = 0.0, a3 = 0.0;
    for (int k = 0; k < W; ++k) {
      a0 += dN[k] * u[k];
      a1 += dN[k] * v[k];
      a2 += N[k] * p[k];
      a3 += dN[k] * p[k];
    }
    double* a = ws.a.data() + 4 * g;
    a[0] = a0, a[1] = a1, a[2] = a2, a[3] = a3;
    ws.theta[g] = phi0 + a2;
  }
}

// Stage 4: Eq. 39 and 41 at every point (engine/reissner_point.hpp), the weighted
// gradient spread over the point's window: f += w B^T g. Returns the energy.
template <int FW>
double pointForces(const Section& sec, const Beam& beam, const ShapeTable& t, bool spread,
                   StrainWorkspace& ws) {
  const double c0 = beam.cos0, s0 = beam.sin0;
  const int W = FW > 0 ? FW : t.width;
  double energy = 0.0;
  for (int g = 0; g < t.points(); ++g) {
    const double* a = ws.a.data() + 4 * g;
    double gv[4];
    const double w = t.weight[g];
    energy += w * pointForce(sec, eq41(c0, s0, a[0], a[1], ws.cs[g], ws.sn[g]), a[3], gv);
    if (!spread) continue;
    const double g0 = w * gv[0], g1 = w * gv[1], g2 = w * gv[2], g3 = w * gv[3];
    const double* N = t.Nw.data() + static_cast<std::ptrdiff_t>(g) * W;
    const double* dN = t.dNw.data() + static_cast<std::ptrdiff_t>(g) * W;
    const int o = t.first[g];
    double *fu = ws.fu.data() + o, *fv = ws.fv.data() + o, *fp = ws.fpsi.data() + o;
    for (int k = 0; k < W; ++k) {
      fu[k] += g0 * dN[k];
      fv[k] += g1 * dN[k];
      fp[k] += g2 * N[k] + g3 * dN[k];
    }
  }
  return energy;
}

// Stage 4 of a table that integrates bending alone (EA = GA = 0: reduced integration of the
// other terms elsewhere): W = EI/2 kappa^2 needs no rotation, g = (0, 0, 0, EI kappa).
template <int FW>
double bendingForces(const Section& sec, const ShapeTable& t, bool spread, StrainWorkspace& ws) {
  const int W = FW > 0 ? FW : t.width;
  double energy = 0.0;
  for (int g = 0; g < t.points(); ++g) {
    const double kappa = ws.a[4 * static_cast<std::size_t>(g) + 3], w = t.weight[g];
    energy += w * 0.5 * sec.EI * kappa * kappa;
    if (!spread) continue;
    const double g3 = w * sec.EI * kappa;
    const double* dN = t.dNw.data() + static_cast<std::ptrdiff_t>(g) * W;
    double* fp = ws.fpsi.data() + t.first[g];
    for (int k = 0; k < W; ++k) fp[k] += g3 * dN[k];
  }
  return energy;
}

// Stages 2 to 4 for one width.
template <int FW>
double pointStages(const Section& sec, const Beam& beam, const ShapeTable& t, bool spread,
                   StrainWorkspace& ws) {
  localVariables<FW>(t, beam.phi0, ws);
  if (sec.EA == 0.0 && sec.GA == 0.0) return bendingForces<FW>(sec, t, spread, ws);
  sinCos(ws.theta.data(), t.points(), ws.sn.data(), ws.cs.data());  // stage 3
  return pointForces<FW>(sec, beam, t, spread, ws);
}

// FEM's elements (2 or 3 nodes) unrolled. Not EFG's wider windows: unrolled, their sums
// (in order, one chain per local variable) ran slower than the loop (spaghetti 220k -> 191k
// steps/s with widths up to 12 unrolled).
double pointStagesOfWidth(const Section& sec, const Beam& beam, const ShapeTable& t, bool spread,
                          StrainWorkspace& ws) {
  switch (t.width) {
    case 2:
      return pointStages<2>(sec, beam, t, spread, ws);
    case 3:
      return pointStages<3>(sec, beam, t, spread, ws);
    default:
      return pointStages<0>(sec, beam, t, spread, ws);
  }
}

}  // namespace

double strainForce(const Section& sec, const Beam& beam, const ShapeTable& t, const double* d,
                   double* f, StrainWorkspace& ws) {
  const int n = t.nodes;
  // A workspace not from reserveStrain is sized here (allocating once) rather than overrun.
  if (static_cast<int>(ws.u.size()) < n || static_cast<int>(ws.theta.size()) < t.points())
    ws.reserve(n, t.points());
  for (int i = 0; i < n; ++i) {  // stage 1: the parameters by kind
    ws.u[i] = d[3 * i];
    ws.v[i] = d[3 * i + 1];
    ws.psi[i] = d[3 * i + 2];
    ws.fu[i] = ws.fv[i] = ws.fpsi[i] = 0.0;
  }
  const double energy = pointStagesOfWidth(sec, beam, t, f != nullptr, ws);
  if (!f) return energy;
  for (int i = 0; i < n; ++i) {  // stage 5: back into the interleaved force
    f[3 * i] += ws.fu[i];
    f[3 * i + 1] += ws.fv[i];
    f[3 * i + 2] += ws.fpsi[i];
  }
  return energy;
}

}  // namespace efgsim
