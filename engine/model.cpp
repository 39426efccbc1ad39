#include "engine/model.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "engine/parameter_classes.hpp"

namespace efgsim {

namespace {

// Eq. 26-35 set up: the slider point must lie on the rail's axis at t = 0; its u, v become
// dependent parameters and xi a generalized coordinate.
void buildJoint(Model& m, const JointSpec& js, const ParameterClasses& classes) {
  Joint j;
  j.name = js.name;
  j.key = js.key;
  j.slider = js.slider;
  j.rail = js.rail;
  j.sliderX = js.sliderAt;
  const Beam& M = m.beams[js.slider];
  const Beam& N = m.beams[js.rail];
  for (const Joint& other : m.joints) {
    if (other.slider == js.slider)
      throw ModelError(js.key + ".slider.beam",
                       "beam '" + M.name + "' already slides in joint '" + other.name + "'");
    if (other.slider == js.rail || other.rail == js.slider)
      throw ModelError(js.key + ".rail", "a beam cannot be both a slider and a rail");
  }
  if (!N.shape->continuousDerivative())
    throw ModelError("beam." + N.name + ".discretization.method",
                     "a rail needs a smooth axis (continuous N'), use method = \"efg\"; with FEM "
                     "the sliding point's velocity jumps at every node");
  if (M.boundary != BoundaryMethod::Modified)
    throw ModelError("beam." + M.name + ".discretization.boundary",
                     "the slider beam needs physical values at the slider point: "
                     "boundary = \"modified\" (or FEM)");
  const int node = M.physicalNode(j.sliderX);
  if (node < 0)
    throw ModelError(js.key + ".slider.at", "no physical parameter at the slider point");
  j.sliderNode = node;
  // The point's position on the rail: project onto N's axis.
  const Eigen::Vector2d P = M.reference(j.sliderX);
  const Eigen::Vector2d e(std::cos(N.phi0), std::sin(N.phi0));
  j.railX0 = (P - N.start).dot(e);
  const double off = std::abs((P - N.start).x() * e.y() - (P - N.start).y() * e.x());
  if (off > 1e-9 * std::max(N.length, M.length))
    throw ModelError(js.key + ".slider", "the slider point (" + std::to_string(P.x()) + ", " +
                                             std::to_string(P.y()) + ") is " + std::to_string(off) +
                                             " off the rail's axis");
  if (j.railX0 < -1e-12 * N.length || j.railX0 > N.length * (1 + 1e-12))
    throw ModelError(js.key + ".slider",
                     "the slider point lies outside its rail (at x = " + std::to_string(j.railX0) +
                         " of [0, " + std::to_string(N.length) + "])");
  j.railX0 = std::clamp(j.railX0, 0.0, N.length);
  if (js.hasAlpha) {  // Eq. 29: alpha is implied by the geometry; a different value is a mistake
    const double implied = std::remainder(M.phi0 - N.phi0, 2.0 * std::acos(-1.0));
    if (std::abs(std::remainder(js.alpha - implied, 2.0 * std::acos(-1.0))) > 1e-9)
      throw ModelError(js.key + ".alpha", "alpha = " + std::to_string(js.alpha) +
                                              " but the beams' axes make " +
                                              std::to_string(implied) + " rad");
  }
  j.uFull = M.offset + 3 * node;
  j.vFull = j.uFull + 1;
  if (m.freeIndex[j.uFull] == -1 || m.freeIndex[j.vFull] == -1)
    throw ModelError(js.key + ".slider",
                     "a support fixes the slider point, which must move with the rail");
  if (m.freeIndex[j.uFull] == -2 || m.freeIndex[j.vFull] == -2)
    throw ModelError(js.key + ".slider", "the slider point is already used by a joint");
  if (classes.tied(j.uFull) || classes.tied(j.vFull))
    throw ModelError(js.key + ".slider",
                     "the slider point is pinned to another beam or on a roller: a slider "
                     "point may not carry another joint (its rail may)");
  m.freeIndex[j.uFull] = m.freeIndex[j.vFull] = -2;
  j.stop = js.stop.enabled;
  if (!std::isfinite(js.stop.stiffness) || !(js.stop.stiffness > 0.0))
    throw ModelError(js.key + ".end_stop.stiffness", "must be positive and finite");
  if (!std::isfinite(js.stop.gap) || js.stop.gap < 0.0 || js.stop.gap >= 0.5 * N.length)
    throw ModelError(js.key + ".end_stop.gap", "must be between 0 and half the rail length");
  j.stopStiffness = js.stop.stiffness;
  j.stopGap = js.stop.gap > 0.0 ? js.stop.gap : N.length / 20000.0;
  m.joints.push_back(j);
}

// Essential boundary conditions (Sec. 3, 6.1): with modified shape functions the parameter at
// the point is fixed (eliminated, as in FEM); with plain MLS the constraint sum_j N_j(x) d_j
// becomes a penalty or Lagrange row.
void addSupports(Model& m, const ModelSpec& spec, ParameterClasses& classes) {
  ShapeEval e;
  for (const SupportSpec& s : spec.supports) {
    const Beam& b = m.beams[s.beam];
    e.reserve(b.shape->evaluationCapacity());
    if (s.hasSlide) {
      const int node = b.physicalNode(s.at);
      if (b.boundary != BoundaryMethod::Modified || node < 0)
        throw ModelError(s.key + ".slide",
                         "a roller needs physical values at its point: "
                         "boundary = \"modified\" (or FEM at a node)");
      addRoller(s, b.offset + 3 * node, classes);
    }
    for (int c = 0; c < 3; ++c) {
      if (!s.fix[c]) continue;
      if (b.boundary == BoundaryMethod::Modified) {
        // Physical values at x: fix the parameter as in FEM (Sec. 3).
        const int node = b.physicalNode(s.at);
        if (node < 0) throw ModelError(s.key + ".at", "no physical parameter at the support");
        classes.fix(b.offset + 3 * node + c);
      } else {
        ConstraintRow row;
        row.method = b.boundary;
        row.penalty = b.penalty;
        row.key = s.key;
        b.shape->evaluate(s.at, e);
        for (std::size_t k = 0; k < e.size(); ++k)
          row.coeffs.emplace_back(b.offset + 3 * e.index[k] + c, e.N[k]);
        m.constraints.push_back(std::move(row));
      }
    }
  }
}

}  // namespace

Model Model::build(const ModelSpec& spec) {
  Model m;
  m.solver = spec.solver;
  m.initial = spec.initial;
  if (spec.beams.empty()) throw ModelError("beam", "a scene needs at least one [[beam]]");
  for (std::size_t i = 0; i < spec.beams.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (spec.beams[i].name == spec.beams[j].name)
        throw ModelError("beam." + spec.beams[i].name + ".name",
                         "two beams are named '" + spec.beams[i].name + "'");
  auto checkBeam = [&](int b, const std::string& key) {
    if (b < 0 || b >= static_cast<int>(spec.beams.size()))
      throw ModelError(key, "refers to a beam that does not exist");
  };
  // Interior points that need physical values on each beam (supports, joints and drives away
  // from the ends); a point outside [0, L] is refused at `atKey`, as `what`.
  std::vector<std::vector<double>> interior(spec.beams.size());
  auto addPoint = [&](int b, double at, const std::string& atKey, const std::string& what) {
    const Eigen::Vector2d ax = spec.beams[b].end - spec.beams[b].start;
    const double L = std::hypot(ax.x(), ax.y());
    if (!(at >= 0.0 && at <= L)) throw ModelError(atKey, what + " lies outside its beam [0, L]");
    if (at > 0.0 && at < L) interior[b].push_back(at);
  };
  for (const SupportSpec& s : spec.supports) {
    checkBeam(s.beam, s.key + ".beam");
    addPoint(s.beam, s.at, s.key + ".at", "support");
  }
  for (const JointSpec& j : spec.joints) {
    checkBeam(j.slider, j.key + ".slider.beam");
    checkBeam(j.rail, j.key + ".rail");
    if (j.slider == j.rail) throw ModelError(j.key + ".rail", "a beam cannot slide along itself");
    addPoint(j.slider, j.sliderAt, j.key + ".slider.at", "the slider point");
  }
  for (const PinSpec& p : spec.pins)
    for (auto [b, at, side] :
         {std::tuple{p.beamA, p.atA, ".a"}, std::tuple{p.beamB, p.atB, ".b"}}) {
      checkBeam(b, p.key + side + ".beam");
      addPoint(b, at, p.key + side + ".at", "the point");
    }
  for (const DriveSpec& d : spec.drives) {
    checkBeam(d.beam, d.key + ".beam");
    addPoint(d.beam, d.at, d.key + ".at", "the point");
  }
  checkMasses(spec, interior);  // engine/point_mass.cpp
  for (std::size_t i = 0; i < spec.beams.size(); ++i) {
    m.beams.push_back(buildBeam(spec.beams[i], interior[i]));
    m.beams.back().offset = m.fullSize;
    m.fullSize += m.beams.back().params();
  }
  m.freeIndex.assign(m.fullSize, 0);
  m.supports = spec.supports;
  // The linear elimination (supports, rollers, pins), then the translational joints on top.
  ParameterClasses classes(m.fullSize);
  addSupports(m, spec, classes);
  addPins(m, spec, classes);
  addDrives(m, spec, classes);  // engine/drive.cpp
  for (int i = 0; i < m.fullSize; ++i)
    if (classes.fixed(i)) m.freeIndex[i] = -1;
  m.masses = buildMasses(m, spec);
  m.hasGravity = spec.hasGravity;
  m.gravity = spec.gravity;
  // A joint's sliding coordinate is a dynamic unknown (its elimination, Eq. 31-35, is set up
  // for the equations of motion); the static solver has no use for it.
  if (!spec.joints.empty() && spec.solver.kind != SolverKind::Dynamic)
    throw ModelError(spec.joints.front().key,
                     "a joint needs solver.kind = \"dynamic\": scenes "
                     "with joints are solved as motion");
  for (const JointSpec& js : spec.joints) buildJoint(m, js, classes);
  classes.number(m.freeIndex, m.freeScale, m.freeSize);
  for (Joint& j : m.joints) j.xi = m.freeSize++;
  numberDrives(m);
  if (!m.drives.empty() && spec.solver.kind != SolverKind::Dynamic)
    throw ModelError(m.drives.front().key, "a drive needs solver.kind = \"dynamic\"");
  for (const LoadSpec& l : spec.loads) {
    checkBeam(l.beam, l.key + ".beam");
    const double L = m.beams[l.beam].length;
    if (l.kind == LoadSpec::Kind::Point && !(l.at >= 0.0 && l.at <= L))
      throw ModelError(l.key + ".at", "load lies outside its beam [0, L]");
    if (!l.force.allFinite() || !std::isfinite(l.moment) || !l.q.allFinite() || !std::isfinite(l.m))
      throw ModelError(l.key, "load values must be finite");
    m.loads.push_back(l);
  }
  return m;
}

int Model::lagrangeCount() const {
  int n = 0;
  for (const auto& c : constraints) n += c.method == BoundaryMethod::Lagrange;
  return n;
}

Model::BeamDofs Model::dofs(int beam) const {
  BeamDofs d;
  const Beam& b = beams[beam];
  std::vector<int> uses(freeSize, 0);
  for (int f : freeIndex)
    if (f >= 0) ++uses[f];
  for (int i = b.offset; i < b.offset + b.params(); ++i) {
    d.free += freeIndex[i] >= 0;
    d.shared += freeIndex[i] >= 0 && uses[freeIndex[i]] > 1;
    d.fixed += freeIndex[i] == -1;
    d.dependent += freeIndex[i] == -2;
  }
  return d;
}

bool Model::anyStop() const {
  return std::any_of(joints.begin(), joints.end(), [](const Joint& j) { return j.stop; });
}

int Model::beamIndex(const std::string& name) const {
  for (std::size_t i = 0; i < beams.size(); ++i)
    if (beams[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace efgsim
