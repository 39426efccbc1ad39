#include "engine/point_mass.hpp"

#include <algorithm>
#include <cmath>

#include "engine/model.hpp"
#include "engine/number_text.hpp"

namespace efgsim {
namespace {

double specLength(const BeamSpec& b) {
  return std::hypot(b.end.x() - b.start.x(), b.end.y() - b.start.y());
}

// A mass needs physical values at its point: refused where the beam has none (plain MLS with
// penalty or Lagrange supports; FEM between nodes).
void checkPlace(const MassSpec& ms, const BeamSpec& b, double L) {
  const std::string where = "beam '" + b.name + "'";
  if (b.disc.boundary != BoundaryMethod::Modified)
    throw ModelError(ms.key + ".beam", "a point mass needs physical values at its point, but " +
                                           where +
                                           " has no physical parameters (boundary = \"penalty\" or "
                                           "\"lagrange\"); use boundary = \"modified\"");
  if (b.disc.method == ShapeMethod::Fem &&
      std::none_of(b.disc.nodes.begin(), b.disc.nodes.end(),
                   [&](double n) { return std::abs(n - ms.at) <= 1e-12 * L; }))
    throw ModelError(ms.key + ".at", "the point mass at x = " + roundTrip(ms.at) +
                                         " lies between the FEM nodes of " + where +
                                         "; put a node there");
}

}  // namespace

void checkMasses(const ModelSpec& spec, std::vector<std::vector<double>>& interior) {
  if (spec.hasGravity && !spec.gravity.allFinite())
    throw ModelError("gravity", "gravity must be finite");
  for (std::size_t i = 0; i < spec.masses.size(); ++i) {
    const MassSpec& ms = spec.masses[i];
    for (std::size_t k = 0; k < i; ++k)
      if (!ms.name.empty() && spec.masses[k].name == ms.name)
        throw ModelError(ms.key + ".name", "two masses are named '" + ms.name + "'");
    if (ms.beam < 0 || ms.beam >= static_cast<int>(spec.beams.size()))
      throw ModelError(ms.key + ".beam", "refers to a beam that does not exist");
    if (!std::isfinite(ms.m) || !(ms.m > 0.0))
      throw ModelError(ms.key + ".m", "the mass m must be positive and finite");
    if (!std::isfinite(ms.J) || ms.J < 0.0)
      throw ModelError(ms.key + ".J", "the rotary inertia J must be finite and not negative");
    const BeamSpec& b = spec.beams[ms.beam];
    const double L = specLength(b);
    if (!(ms.at >= 0.0 && ms.at <= L))
      throw ModelError(ms.key + ".at", "the point mass lies outside its beam [0, L]");
    checkPlace(ms, b, L);
    if (ms.at > 0.0 && ms.at < L) interior[ms.beam].push_back(ms.at);
  }
}

std::vector<PointMass> buildMasses(const Model& model, const ModelSpec& spec) {
  std::vector<PointMass> out;
  for (const MassSpec& ms : spec.masses) {
    const Beam& b = model.beams[ms.beam];
    PointMass p;
    p.name = ms.name;
    p.beam = ms.beam;
    p.at = ms.at;
    p.m = ms.m;
    p.J = ms.J;
    p.key = ms.key;
    p.node = b.physicalNode(ms.at);
    if (p.node < 0) throw ModelError(ms.key + ".at", "no physical parameter at the point mass");
    p.full = b.offset + 3 * p.node;
    out.push_back(p);
  }
  return out;
}

}  // namespace efgsim
