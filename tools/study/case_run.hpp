#pragma once
// One case of a study: the scene with the case's overrides, run in this process, measuring
// each metric and the cost (wall time of building and of running, steps, right-hand-side
// evaluations, unknowns). Results go to a case.json that `study --collect` reads back.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tools/scene/scene_loader.hpp"
#include "tools/study/metric.hpp"

namespace efgsim {

struct CaseResult {
  std::vector<std::string> metrics;  // their texts, so that a reference is matched by name
  double tEnd = 0.0;                 // dynamic: the run's end (the rms sample times)
  bool ok = true;
  std::string message;                      // why the run failed
  std::vector<std::vector<double>> values;  // per metric: one value, or the rms samples
  std::vector<std::string> missing;         // per metric: why there is no value ("" if there is)
  double wallBuild = 0.0, wallRun = 0.0;    // [s]
  long steps = 0, rhsEvaluations = 0, iterations = 0;
  int unknowns = 0;
};

// Throws InputError (naming the --metric) if a metric does not fit the scene (unknown column, time
// outside the run, a static metric on a dynamic scene, ...), SceneError if the scene does not
// build. A solver failure is a result (ok = false).
CaseResult runCase(const Scene& scene, const std::vector<Metric>& metrics);

nlohmann::json toJson(const CaseResult& r);
CaseResult caseFromJson(const nlohmann::json& j);  // throws std::runtime_error

}  // namespace efgsim
