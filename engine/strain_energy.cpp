#include "engine/strain_energy.hpp"

namespace efgsim {

double strainEnergy(const Model& model, const Eigen::VectorXd& d, bool linear,
                    Eigen::VectorXd* f, std::vector<Eigen::Triplet<double>>* K) {
  double energy = 0.0;
  for (const Beam& b : model.beams) {
    const auto db = d.segment(b.offset, b.params());
    double* fb = f ? f->data() + b.offset : nullptr;
    MatrixSink sink = [&](int r, int c, double v) {
      K->emplace_back(b.offset + r, b.offset + c, v);
    };
    const MatrixSink* ks = K ? &sink : nullptr;
    // Eq. 39 split by term so that axial and shear may use reduced integration.
    const Section membrane{b.section.EA, b.section.GA, 0.0};
    const Section bending{0.0, 0.0, b.section.EI};
    energy += integrateStrain(membrane, b.phi0, *b.membrane, db, linear, fb, ks);
    energy += integrateStrain(bending, b.phi0, *b.bending, db, linear, fb, ks);
  }
  return energy;
}

}  // namespace efgsim
