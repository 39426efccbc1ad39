#include "engine/snapshot.hpp"

#include <algorithm>
#include <cmath>

#include "engine/dynamics.hpp"

namespace efgsim {
namespace {

Eigen::Vector2d positionAt(const Beam& b, const Eigen::VectorXd& d, double x) {
  return b.reference(x) + fieldAt(b, d, x).head<2>();
}

// The direction of a beam's deformed axis at x, from its shape functions' derivatives.
double tangentAngle(const Beam& b, const Eigen::VectorXd& d, double x) {
  ShapeEval e;
  e.reserve(b.shape->evaluationCapacity());
  b.shape->evaluate(std::clamp(x, 0.0, b.length), e);
  Eigen::Vector2d t(std::cos(b.phi0), std::sin(b.phi0));
  for (std::size_t k = 0; k < e.size(); ++k) t += e.dN[k] * d.segment<2>(b.offset + 3 * e.index[k]);
  return std::atan2(t.y(), t.x());
}

}  // namespace

Eigen::Vector2d Snapshot::lower() const {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY);
  for (const auto& b : beams)
    for (const auto& p : b.centerline) lo = lo.cwiseMin(p);
  return lo;
}

Eigen::Vector2d Snapshot::upper() const {
  Eigen::Vector2d hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const auto& b : beams)
    for (const auto& p : b.centerline) hi = hi.cwiseMax(p);
  return hi;
}

Snapshot makeSnapshot(const Model& model, const Eigen::VectorXd& d, double t, int samples) {
  Snapshot s;
  s.t = t;
  samples = std::max(samples, 2);
  for (const Beam& b : model.beams) {
    Snapshot::BeamCurve c;
    c.name = b.name;
    for (int k = 0; k < samples; ++k)
      c.centerline.push_back(positionAt(b, d, b.length * k / (samples - 1)));
    for (int i = 0; i < b.nodes(); ++i)
      c.nodes.push_back(positionAt(b, d, b.shape->nodePosition(i)));
    s.beams.push_back(std::move(c));
  }
  for (const SupportSpec& sp : model.supports)
    s.supports.push_back({positionAt(model.beams[sp.beam], d, sp.at), sp.fix[0], sp.fix[1],
                          sp.fix[2], sp.hasSlide, std::atan2(sp.slide.y(), sp.slide.x())});
  for (const Pin& pin : model.pins)
    s.pins.push_back(
        {positionAt(model.beams[pin.beam[0]], d, pin.at[0]), pin.kind == PinSpec::Kind::Rigid});
  for (const PointMass& p : model.masses) {
    const Beam& b = model.beams[p.beam];
    const double beamMass = b.rhoA * b.length;
    s.masses.push_back({positionAt(b, d, p.at), beamMass > 0.0 ? p.m / beamMass : 1.0});
  }
  for (const Drive& dr : model.drives)  // where d puts it (a state's d holds g(t))
    s.drives.push_back(
        {dr.name, positionAt(model.beams[dr.beam], d, dr.at), dr.component, dr.profile.rate(t)});
  s.hasGravity = model.hasGravity;
  s.gravity = model.gravity;
  for (const LoadSpec& l : model.loads) {
    const double factor = l.history.factor(t);
    const Beam& b = model.beams[l.beam];
    if (l.kind == LoadSpec::Kind::Point)
      s.loads.push_back({positionAt(b, d, l.at), factor * l.force, factor * l.moment});
  }
  return s;
}

Snapshot makeSnapshot(const Dynamics& dyn, const State& st, int samples) {
  const Model& m = dyn.model();
  Eigen::VectorXd d(m.fullSize);
  dyn.expand(st.q, d);
  Snapshot s = makeSnapshot(m, d, st.t, samples);
  for (std::size_t k = 0; k < m.joints.size(); ++k) {
    const Joint& j = m.joints[k];
    const Beam& N = m.beams[j.rail];
    const double x = j.railX0 + st.q[j.xi];
    s.sleeves.push_back({j.name, positionAt(m.beams[j.slider], d, j.sliderX), tangentAngle(N, d, x),
                         dyn.stopSide(static_cast<int>(k), st.q) != 0});
    if (j.stop)
      for (double end : {0.0, N.length})
        s.stops.push_back({positionAt(N, d, end), tangentAngle(N, d, end)});
  }
  return s;
}

}  // namespace efgsim
