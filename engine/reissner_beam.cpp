#include "engine/reissner_beam.hpp"

#include <cmath>

#include "engine/reissner_point.hpp"

namespace efgsim {

namespace {

// theta = phi0 + psi, its cosine and sine from libm.
inline Eq41 eq41Of(double c0, double s0, double phi0, const LocalVars& a) {
  const double th = phi0 + a[2];
  return eq41(c0, s0, a[0], a[1], std::cos(th), std::sin(th));
}

}  // namespace

Strains reissnerStrains(double phi0, const LocalVars& a) {
  const Eq41 k = eq41Of(std::cos(phi0), std::sin(phi0), phi0, a);
  return {k.eps, k.gam, a[3]};
}

// The Hessian from the second derivatives of the strains: only the (u', psi), (v', psi),
// (psi, psi) entries are nonzero.
PointResponse reissnerPoint(const Section& sec, double phi0, const LocalVars& a, bool linear,
                            bool hessian) {
  const LocalVars at = linear ? LocalVars::Zero() : a;
  const Eq41 k = eq41Of(std::cos(phi0), std::sin(phi0), phi0, at);
  PointResponse r;
  if (!linear) {
    double g[4];
    r.W = pointForce(sec, k, a[3], g);
    r.g = Eigen::Vector4d(g[0], g[1], g[2], g[3]);
    if (!hessian) return r;
  }
  const double c = k.c, s = k.s, eps = k.eps, gam = k.gam;
  const Eigen::Vector4d de(c, s, gam, 0.0);
  const Eigen::Vector4d dg(-s, c, -(1.0 + eps), 0.0);
  Eigen::Matrix4d d2e = Eigen::Matrix4d::Zero(), d2g = Eigen::Matrix4d::Zero();
  d2e(0, 2) = d2e(2, 0) = -s;
  d2e(1, 2) = d2e(2, 1) = c;
  d2e(2, 2) = -(1.0 + eps);
  d2g(0, 2) = d2g(2, 0) = -c;
  d2g(1, 2) = d2g(2, 1) = -s;
  d2g(2, 2) = -gam;
  r.H = sec.EA * (de * de.transpose() + eps * d2e) + sec.GA * (dg * dg.transpose() + gam * d2g);
  r.H(3, 3) += sec.EI;
  if (linear) {  // the quadratic expansion about the undeformed state
    r.g = r.H * a;
    r.W = 0.5 * a.dot(r.g);
  }
  return r;
}

namespace {

// K += w b_i^T H b_j for every node pair of a Gauss point (entries [b, e) of the table): node
// block (i, j) of the integral of B^T H B, handed to add(row, col, value) in beam-local
// numbering.
template <class Add>
void addPointTangent(const ShapeTable& t, int b, int e, double w, const Eigen::Matrix4d& H,
                     Add&& add) {
  for (int k = b; k < e; ++k) {
    const double Ni = t.N[k], dNi = t.dN[k];
    // rows of b_i H: (dN_i H_0., dN_i H_1., N_i H_2. + dN_i H_3.)
    Eigen::Matrix<double, 3, 4> bH;
    bH.row(0) = dNi * H.row(0);
    bH.row(1) = dNi * H.row(1);
    bH.row(2) = Ni * H.row(2) + dNi * H.row(3);
    for (int l = b; l < e; ++l) {
      const double Nj = t.N[l], dNj = t.dN[l];
      const int ri = 3 * t.index[k], cj = 3 * t.index[l];
      for (int row = 0; row < 3; ++row) {
        add(ri + row, cj, w * bH(row, 0) * dNj);
        add(ri + row, cj + 1, w * bH(row, 1) * dNj);
        add(ri + row, cj + 2, w * (bH(row, 2) * Nj + bH(row, 3) * dNj));
      }
    }
  }
}

// a = B d at Gauss point g: u' = sum N_i' u_i, v' = sum N_i' v_i, psi = sum N_i psi_i,
// psi' = sum N_i' psi_i.
LocalVars localVars(const ShapeTable& t, int g, const Eigen::Ref<const Eigen::VectorXd>& d) {
  LocalVars a = LocalVars::Zero();
  for (int k = t.start[g]; k < t.start[g + 1]; ++k) {
    const int i = t.index[k];
    a[0] += t.dN[k] * d[3 * i];
    a[1] += t.dN[k] * d[3 * i + 1];
    a[2] += t.N[k] * d[3 * i + 2];
    a[3] += t.dN[k] * d[3 * i + 2];
  }
  return a;
}

}  // namespace

double integrateStrain(const Section& sec, double phi0, const ShapeTable& t,
                       const Eigen::Ref<const Eigen::VectorXd>& d, bool linear, double* f,
                       const MatrixSink* K) {
  double energy = 0.0;
  const double c0 = std::cos(phi0), s0 = std::sin(phi0);
  const bool fast = !linear && !K;
  for (int g = 0; g < t.points(); ++g) {
    const int b = t.start[g], e = t.start[g + 1];
    const LocalVars a = localVars(t, g, d);
    const double w = t.weight[g];
    double gv[4];
    PointResponse r;
    if (fast) {
      energy += w * pointForce(sec, eq41Of(c0, s0, phi0, a), a[3], gv);
    } else {
      r = reissnerPoint(sec, phi0, a, linear, K != nullptr);
      energy += w * r.W;
      for (int k = 0; k < 4; ++k) gv[k] = r.g[k];
    }
    if (f) {  // f_int = integral of B^T g
      for (int k = b; k < e; ++k) {
        const int i = t.index[k];
        f[3 * i] += w * t.dN[k] * gv[0];
        f[3 * i + 1] += w * t.dN[k] * gv[1];
        f[3 * i + 2] += w * (t.N[k] * gv[2] + t.dN[k] * gv[3]);
      }
    }
    if (K)  // K = integral of B^T H B
      addPointTangent(t, b, e, w, r.H, [K](int row, int col, double v) {
        if (v != 0.0) (*K)(row, col, v);
      });
  }
  return energy;
}

void integrateTangent(const Section& sec, double phi0, const ShapeTable& t,
                      const Eigen::Ref<const Eigen::VectorXd>& d, bool linear,
                      Eigen::Ref<Eigen::MatrixXd> K) {
  for (int g = 0; g < t.points(); ++g) {
    const PointResponse r = reissnerPoint(sec, phi0, localVars(t, g, d), linear, true);
    addPointTangent(t, t.start[g], t.start[g + 1], t.weight[g], r.H,
                    [&K](int row, int col, double v) { K(row, col) += v; });
  }
}

}  // namespace efgsim
