#include "tools/efgsim/static_report.hpp"

#include <algorithm>
#include <fmt/format.h>

#include "engine/loads.hpp"
#include "engine/strain_energy.hpp"

namespace efgsim {

nlohmann::json endProbes(const Model& model, const Eigen::VectorXd& d) {
  nlohmann::json probes = nlohmann::json::object();
  for (const Beam& b : model.beams) {
    for (auto [label, x] : {std::pair{"start", 0.0}, std::pair{"end", b.length}}) {
      const Eigen::Vector3d f = fieldAt(b, d, x);
      probes[b.name + "." + label] = {{"u", f[0]}, {"v", f[1]}, {"phi", f[2]}};
    }
  }
  return probes;
}

std::string stabilityMatrix(const Model& model) {
  return model.lagrangeCount() > 0
             ? "tangent stiffness on the free parameters, reduced to the null space of the "
               "Lagrange constraints"
             : "tangent stiffness on the free parameters";
}

std::string stabilityWarning(const Model& model, const StaticResult& r) {
  if (r.negativePivots == 0) return "";
  if (r.negativePivots < 0)
    return "the stability of the equilibrium is undetermined: a zero pivot in the " +
           stabilityMatrix(model) + " (a critical point: the tangent is singular)";
  return fmt::format(
      "the equilibrium found is unstable: {} negative pivot{} (negative eigenvalues) in the {}; "
      "a stable equilibrium, e.g. a buckled shape, may exist",
      r.negativePivots, r.negativePivots == 1 ? "" : "s", stabilityMatrix(model));
}

nlohmann::json staticSummary(const std::string& sceneFile, const Model& model,
                             const StaticResult& r, double wallSeconds) {
  nlohmann::json j;
  j["scene"] = sceneFile;
  j["kind"] = "static";
  j["linear"] = model.solver.linear;
  j["dofs"] = model.freeSize + model.lagrangeCount();
  j["free_parameters"] = model.freeSize;
  j["lagrange_multipliers"] = model.lagrangeCount();
  j["load_steps"] = r.loadStepsDone;
  j["newton_iterations"] = r.iterations;
  j["relative_residual"] = r.residual;
  j["relative_residual_floor"] = r.residualFloor;
  // Stability: the negative pivots of the tangent's LDL^T on the admissible variations.
  j["stability_matrix"] = stabilityMatrix(model);
  j["negative_pivots"] =
      r.negativePivots >= 0 ? nlohmann::json(r.negativePivots) : nlohmann::json();
  j["stable"] = r.negativePivots >= 0 ? nlohmann::json(r.negativePivots == 0) : nlohmann::json();
  j["wall_s"] = wallSeconds;
  j["strain_energy"] = strainEnergy(model, r.d, model.solver.linear, nullptr, nullptr);
  j["external_work"] = externalLoad(model).dot(r.d);
  j["probes"] = endProbes(model, r.d);
  nlohmann::json beams = nlohmann::json::array();
  for (const Beam& b : model.beams)
    beams.push_back(
        {{"name", b.name}, {"shape", b.shape->kind()}, {"nodes", b.nodes()}, {"length", b.length}});
  j["beams"] = beams;
  return j;
}

std::string deformedCsv(const Model& model, const Eigen::VectorXd& d) {
  return "beam,s,x,y,u,v,phi\n" + deformedRows(model, d, "");
}

std::string deformedRows(const Model& model, const Eigen::VectorXd& d, const std::string& prefix) {
  std::string out;
  for (const Beam& b : model.beams) {
    const int samples = std::max(200, 20 * b.nodes());
    for (int k = 0; k <= samples; ++k) {
      const double s = b.length * k / samples;
      const Eigen::Vector3d f = fieldAt(b, d, s);
      const Eigen::Vector2d p = b.reference(s) + f.head<2>();
      out += prefix + fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", b.name, s,
                                  p.x(), p.y(), f[0], f[1], f[2]);
    }
  }
  return out;
}

}  // namespace efgsim
