#pragma once
// The file names of a study's charts. A name starts with the metric's place in the --metric
// list (and the setting's in the --vary list), so distinct charts never share a file, however
// alike their texts; a readable, shortened form of the texts follows:
//   pareto_1_spaghetti.end.x_5.png, convergence_1_2_spaghetti.end.x_5_solver.dt.png
#include <cstddef>
#include <string>

namespace efgsim {

// metric: 0-based index into the plan's metrics (written from 1).
std::string paretoChartName(std::size_t metric, const std::string& metricText);
// setting: 0-based index into the plan's variations (written from 1).
std::string convergenceChartName(std::size_t metric, const std::string& metricText,
                                 std::size_t setting, const std::string& settingPath);

}  // namespace efgsim
