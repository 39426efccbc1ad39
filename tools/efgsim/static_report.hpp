#pragma once
// What `efgsim run` writes for a static scene: summary.json (probes at the beam ends) and
// deformed.csv (the deformed centerlines, sampled through the shape functions).
#include <nlohmann/json.hpp>
#include <string>

#include "engine/model.hpp"
#include "engine/static_solver.hpp"

namespace efgsim {

// Displacements u, v (global X, Y) and rotation phi at both ends of every beam, keyed
// "<beam>.start" and "<beam>.end".
nlohmann::json endProbes(const Model& model, const Eigen::VectorXd& d);

// What the stability count is taken of (summary.json "stability_matrix").
std::string stabilityMatrix(const Model& model);
// Empty when the equilibrium is stable (no negative pivot); otherwise the warning for stderr.
std::string stabilityWarning(const Model& model, const StaticResult& result);

nlohmann::json staticSummary(const std::string& sceneFile, const Model& model,
                             const StaticResult& result, double wallSeconds);

// Columns: beam, s (material coordinate), x, y (deformed position), u, v, phi; the centerline
// sampled through the shape functions (at least 200 points or 20 per node per beam).
std::string deformedCsv(const Model& model, const Eigen::VectorXd& d);
// The same rows prefixed by a time column "t," and without the header.
std::string deformedRows(const Model& model, const Eigen::VectorXd& d, const std::string& prefix);

}  // namespace efgsim
