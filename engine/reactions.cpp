#include "engine/reactions.hpp"

#include <Eigen/Dense>

#include "engine/strain_energy.hpp"

namespace efgsim {
namespace {

// R = M_full dddot + f_int - f_ext - f_g on the full parameters at (t, q, qdot).
Eigen::VectorXd fullResidual(const Dynamics& dyn, const State& s) {
  const Model& m = dyn.model();
  DynamicsWorkspace ws = dyn.workspace();
  Eigen::VectorXd qdd(dyn.size());
  dyn.acceleration(s.t, -1, s.q, s.qdot, qdd, ws);
  Eigen::VectorXd r(m.fullSize), fext(m.fullSize), d(m.fullSize);
  dyn.fullInertiaForce(s.q, s.qdot, qdd, r);
  dyn.expand(s.q, d);
  Eigen::VectorXd fint = Eigen::VectorXd::Zero(m.fullSize);
  strainEnergy(m, d, false, &fint, nullptr);  // Eq. 39, without the penalty rows
  dyn.externalForce(s.t, -1, fext);
  r += fint - fext;
  if (dyn.hasGravity()) r -= dyn.gravityForce();
  return r;
}

// The multipliers of the penalty and Lagrange rows: min |R - G' lambda| (G G' is small and
// positive definite: one row per constrained component of each such support).
Eigen::VectorXd rowMultipliers(const Model& m, const Eigen::VectorXd& r) {
  const int k = static_cast<int>(m.constraints.size());
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(k, m.fullSize);
  for (int i = 0; i < k; ++i)
    for (auto [j, v] : m.constraints[i].coeffs) G(i, j) += v;
  return (G * G.transpose()).ldlt().solve(G * r);
}

}  // namespace

std::vector<SupportReaction> supportReactions(const Dynamics& dyn, const State& s) {
  const Model& m = dyn.model();
  std::vector<SupportReaction> out;
  bool any = false;
  for (const SupportSpec& sp : m.supports) any = any || !sp.name.empty();
  if (!any) return out;
  const Eigen::VectorXd r = fullResidual(dyn, s);
  const Eigen::VectorXd lambda = m.constraints.empty() ? Eigen::VectorXd() : rowMultipliers(m, r);
  // Constraint rows are made in the order of the supports and their fixed components
  // (engine/model.cpp, addSupports).
  int row = 0;
  for (const SupportSpec& sp : m.supports) {
    const Beam& b = m.beams[sp.beam];
    SupportReaction sr;
    sr.fixed = sp.fix;
    const int node = b.boundary == BoundaryMethod::Modified ? b.physicalNode(sp.at) : -1;
    for (int c = 0; c < 3; ++c) {
      if (!sp.fix[c]) continue;
      if (b.boundary == BoundaryMethod::Modified)
        sr.value[c] = r[b.offset + 3 * node + c];
      else
        sr.value[c] = lambda[row++];
    }
    if (!sp.name.empty()) out.push_back(sr);
  }
  return out;
}

}  // namespace efgsim
