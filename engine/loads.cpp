#include "engine/loads.hpp"

namespace efgsim {

Eigen::VectorXd loadVector(const Model& model, const LoadSpec& l) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model.fullSize);
  const Beam& b = model.beams[l.beam];
  if (l.kind == LoadSpec::Kind::Point) {
    ShapeEval e;
    e.reserve(b.shape->evaluationCapacity());
    b.shape->evaluate(l.at, e);
    for (std::size_t k = 0; k < e.size(); ++k) {
      const int i = b.offset + 3 * e.index[k];
      f[i] += e.N[k] * l.force.x();
      f[i + 1] += e.N[k] * l.force.y();
      f[i + 2] += e.N[k] * l.moment;
    }
  } else {
    const ShapeTable& t = *b.bending;
    for (int g = 0; g < t.points(); ++g)
      for (int k = t.start[g]; k < t.start[g + 1]; ++k) {
        const int i = b.offset + 3 * t.index[k];
        const double wN = t.weight[g] * t.N[k];
        f[i] += wN * l.q.x();
        f[i + 1] += wN * l.q.y();
        f[i + 2] += wN * l.m;
      }
  }
  return f;
}

Eigen::VectorXd externalLoad(const Model& model) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model.fullSize);
  for (const LoadSpec& l : model.loads) f += loadVector(model, l);
  if (model.hasGravity) f += gravityLoad(model);  // statics: the weight is a dead load too
  return f;
}

// Gravity, a consistent load: f_{3i+c} = integral rhoA g_c N_i dx (c = u, v) with the mass
// matrix's Gauss rule, plus m g_c at each point mass's physical node.
Eigen::VectorXd gravityLoad(const Model& model) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(model.fullSize);
  const Eigen::Vector2d g = model.gravity;
  for (const Beam& b : model.beams) {
    const ShapeTable& t = *b.bending;
    for (int gp = 0; gp < t.points(); ++gp)
      for (int k = t.start[gp]; k < t.start[gp + 1]; ++k) {
        const int i = b.offset + 3 * t.index[k];
        const double wN = t.weight[gp] * t.N[k] * b.rhoA;
        f[i] += wN * g.x();
        f[i + 1] += wN * g.y();
      }
  }
  for (const PointMass& p : model.masses) {
    f[p.full] += p.m * g.x();
    f[p.full + 1] += p.m * g.y();
  }
  return f;
}

}  // namespace efgsim
