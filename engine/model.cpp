#include "engine/model.hpp"

#include <cmath>

namespace efgsim {

Model Model::build(const ModelSpec& spec) {
  Model m;
  m.solver = spec.solver;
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
  // Interior points that need physical values on each beam (supports away from the ends).
  std::vector<std::vector<double>> interior(spec.beams.size());
  for (const SupportSpec& s : spec.supports) {
    checkBeam(s.beam, s.key + ".beam");
    const double L = (spec.beams[s.beam].end - spec.beams[s.beam].start).norm();
    if (!(s.at >= 0.0 && s.at <= L))
      throw ModelError(s.key + ".at", "support lies outside its beam [0, L]");
    if (s.at > 0.0 && s.at < L) interior[s.beam].push_back(s.at);
  }
  for (std::size_t i = 0; i < spec.beams.size(); ++i) {
    m.beams.push_back(buildBeam(spec.beams[i], interior[i]));
    m.beams.back().offset = m.fullSize;
    m.fullSize += m.beams.back().params();
  }
  m.freeIndex.assign(m.fullSize, 0);
  ShapeEval e;
  for (const SupportSpec& s : spec.supports) {
    const Beam& b = m.beams[s.beam];
    e.reserve(b.shape->maxSupport());
    for (int c = 0; c < 3; ++c) {
      if (!s.fix[c]) continue;
      if (b.boundary == BoundaryMethod::Modified) {
        // Physical values at x: fix the parameter as in FEM (Sec. 3).
        int node = -1;
        for (int i = 0; i < b.nodes() && node < 0; ++i) {
          const auto p = b.shape->physicalPoint(i);
          if (p && std::abs(*p - s.at) <= 1e-12 * b.length) node = i;
        }
        if (node < 0) throw ModelError(s.key + ".at", "no physical parameter at the support");
        m.freeIndex[b.offset + 3 * node + c] = -1;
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
  for (int& f : m.freeIndex)
    if (f >= 0) f = m.freeSize++;
  for (const LoadSpec& l : spec.loads) {
    checkBeam(l.beam, l.key + ".beam");
    const double L = m.beams[l.beam].length;
    if (l.kind == LoadSpec::Kind::Point && !(l.at >= 0.0 && l.at <= L))
      throw ModelError(l.key + ".at", "load lies outside its beam [0, L]");
    if (!l.force.allFinite() || !std::isfinite(l.moment) || !l.q.allFinite() ||
        !std::isfinite(l.m))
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

int Model::beamIndex(const std::string& name) const {
  for (std::size_t i = 0; i < beams.size(); ++i)
    if (beams[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace efgsim
