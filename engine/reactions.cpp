#include "engine/reactions.hpp"

#include <Eigen/Dense>
#include <algorithm>

#include "engine/strain_energy.hpp"

namespace efgsim {
namespace {

// R = M_full dddot + f_int - f_ext - f_g on the full parameters at (t, q, qdot); the drives'
// reactions (engine/drive.hpp) into `drives`.
Eigen::VectorXd fullResidual(const Dynamics& dyn, const State& s, std::vector<double>& drives) {
  const Model& m = dyn.model();
  DynamicsWorkspace ws = dyn.workspace();
  Eigen::VectorXd qdd(dyn.size());
  dyn.acceleration(s.t, -1, s.q, s.qdot, qdd, ws);
  drives = ws.driveReaction;
  Eigen::VectorXd r(m.fullSize), fext(m.fullSize), d(m.fullSize);
  dyn.fullInertiaForce(s.q, s.qdot, qdd, r);
  dyn.expand(s.q, d);
  Eigen::VectorXd fint = Eigen::VectorXd::Zero(m.fullSize);
  strainEnergy(m, d, m.solver.linear, &fint, nullptr);  // Eq. 39, without the penalty rows
  dyn.externalForce(s.t, -1, fext);
  r += fint - fext;
  if (dyn.hasGravity()) r -= dyn.gravityForce();
  return r;
}

// A parameter fixed by a support may still carry a joint's dependent rows: the slider point of
// a translational joint follows the rail, d_B = sum_i N*_i(s) d_i + ..., also through the
// rail's fixed parameters. The support then holds what the joint passes on, R_i = res_i +
// N*_i(s) res_B (J' res with the fixed parameter taken as free), where res_B = F_B is the
// force the joint exerts on the slider beam at B and -F_B N*_i(s) its reaction on the rail.
// (Another joint kind adds its own dependent rows here the same way.)
void passJointRows(const Dynamics& dyn, const State& s, Eigen::VectorXd& r) {
  const Model& m = dyn.model();
  if (m.joints.empty()) return;
  DynamicsWorkspace ws = dyn.workspace();
  Eigen::VectorXd d(m.fullSize);
  dyn.expand(s.q, d, ws);
  for (std::size_t k = 0; k < m.joints.size(); ++k) {
    const Joint& j = m.joints[k];
    const Eigen::Vector2d F(r[j.uFull], r[j.vFull]);
    const Beam& N = m.beams[j.rail];
    const ShapeEval& e = ws.joints[k].rail;
    for (std::size_t n = 0; n < e.size(); ++n) {
      const int i = N.offset + 3 * e.index[n];
      r[i] += e.N[n] * F.x();
      r[i + 1] += e.N[n] * F.y();
    }
  }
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

// Sum of R over parameter i and those pins tie to it (transitively: several beams may meet).
double pinnedSum(const Model& m, const Eigen::VectorXd& r, int i) {
  std::vector<int> group{i};
  for (std::size_t g = 0; g < group.size(); ++g)
    for (const Pin& p : m.pins)
      for (int c = 0; c < p.components(); ++c)
        for (int side = 0; side < 2; ++side)
          if (p.first[side] + c == group[g] &&
              std::find(group.begin(), group.end(), p.first[1 - side] + c) == group.end())
            group.push_back(p.first[1 - side] + c);
  double sum = 0.0;
  for (int k : group) sum += r[k];
  return sum;
}

std::vector<SupportReaction> supportReactions(const Model& m, const Eigen::VectorXd& r) {
  std::vector<SupportReaction> out;
  const Eigen::VectorXd lambda = m.constraints.empty() ? Eigen::VectorXd() : rowMultipliers(m, r);
  // Constraint rows are made in the order of the supports and their fixed components
  // (engine/model.cpp, addSupports).
  int row = 0;
  for (const SupportSpec& sp : m.supports) {
    const Beam& b = m.beams[sp.beam];
    SupportReaction sr;
    sr.fixed = sp.fix;
    if (sp.hasSlide) sr.fixed[0] = sr.fixed[1] = true;  // the force normal to the roller
    const int node = b.boundary == BoundaryMethod::Modified ? b.physicalNode(sp.at) : -1;
    for (int c = 0; c < 3; ++c) {
      if (!sr.fixed[c]) continue;
      if (b.boundary == BoundaryMethod::Modified)
        sr.value[c] = pinnedSum(m, r, b.offset + 3 * node + c);
      else if (sp.fix[c])
        sr.value[c] = lambda[row++];
    }
    if (!sp.name.empty()) out.push_back(sr);
  }
  return out;
}

}  // namespace

Reactions reactions(const Dynamics& dyn, const State& s) {
  const Model& m = dyn.model();
  Reactions out;
  bool any = !m.pins.empty() || !m.drives.empty();
  for (const SupportSpec& sp : m.supports) any = any || !sp.name.empty();
  if (!any) return out;
  Eigen::VectorXd r = fullResidual(dyn, s, out.drives);
  passJointRows(dyn, s, r);
  out.supports = supportReactions(m, r);
  for (const Pin& p : m.pins) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (int c = 0; c < p.components(); ++c) f[c] = r[p.first[0] + c];
    out.pins.push_back(f);
  }
  return out;
}

}  // namespace efgsim
