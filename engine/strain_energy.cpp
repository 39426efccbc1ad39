#include "engine/strain_energy.hpp"

#include <optional>

namespace efgsim {

double strainEnergy(const Model& model, const Eigen::VectorXd& d, bool linear, Eigen::VectorXd* f,
                    std::vector<Eigen::Triplet<double>>* K) {
  double energy = 0.0;
  for (const Beam& b : model.beams) {
    const auto db = d.segment(b.offset, b.params());
    double* fb = f ? f->data() + b.offset : nullptr;
    // The sink exists only when a tangent is wanted: the force path allocates nothing.
    std::optional<MatrixSink> sink;
    if (K)
      sink = [&K, off = b.offset](int r, int c, double v) { K->emplace_back(off + r, off + c, v); };
    const MatrixSink* ks = sink ? &*sink : nullptr;
    // Eq. 39, split by term where axial and shear use reduced integration.
    if (b.membrane == b.bending) {
      energy += integrateStrain(b.section, b.phi0, *b.bending, db, linear, fb, ks);
    } else {
      const Section membrane{b.section.EA, b.section.GA, 0.0};
      const Section bending{0.0, 0.0, b.section.EI};
      energy += integrateStrain(membrane, b.phi0, *b.membrane, db, linear, fb, ks);
      energy += integrateStrain(bending, b.phi0, *b.bending, db, linear, fb, ks);
    }
  }
  return energy;
}

double internalForce(const Model& model, const Eigen::VectorXd& d, Eigen::VectorXd* f,
                     StrainWorkspace& ws) {
  double energy = 0.0;
  for (const Beam& b : model.beams) {
    const double* db = d.data() + b.offset;
    double* fb = f ? f->data() + b.offset : nullptr;
    if (b.membrane == b.bending) {
      energy += strainForce(b.section, b, *b.bending, db, fb, ws);
    } else {  // as strainEnergy: reduced integration of the axial and shear terms
      const Section membrane{b.section.EA, b.section.GA, 0.0};
      const Section bending{0.0, 0.0, b.section.EI};
      energy += strainForce(membrane, b, *b.membrane, db, fb, ws);
      energy += strainForce(bending, b, *b.bending, db, fb, ws);
    }
  }
  return energy;
}

StrainWorkspace reserveStrain(const Model& model) {
  StrainWorkspace ws;
  for (const Beam& b : model.beams)
    for (const ShapeTable* t : {b.membrane.get(), b.bending.get()})
      if (t) ws.reserve(t->nodes, t->points());
  return ws;
}

void strainTangent(const Model& model, const Eigen::VectorXd& d, bool linear, Eigen::MatrixXd& K) {
  for (const Beam& b : model.beams) {
    const auto db = d.segment(b.offset, b.params());
    auto Kb = K.block(b.offset, b.offset, b.params(), b.params());
    if (b.membrane == b.bending) {
      integrateTangent(b.section, b.phi0, *b.bending, db, linear, Kb);
    } else {
      const Section membrane{b.section.EA, b.section.GA, 0.0};
      const Section bending{0.0, 0.0, b.section.EI};
      integrateTangent(membrane, b.phi0, *b.membrane, db, linear, Kb);
      integrateTangent(bending, b.phi0, *b.bending, db, linear, Kb);
    }
  }
}

}  // namespace efgsim
