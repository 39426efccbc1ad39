#pragma once
// `study --pivot ROW,COLUMN`: a study's metric as a two-way table, the values of one varied
// setting as rows and those of another as columns (e.g. the paper's Fig. 6: the support
// radius against the boundary method), written to DIR/pivot.md with study.csv and study.md.
// With more settings varied there is one table per combination of the others' values, and one
// per metric. The cells (--pivot-cells) are
//   value           the metric (an rms: metric: its RMS error, as in study.md),
//   ratio           the metric divided by the case's reference value (e.g. w / w_ex),
//   relative_error  the relative error of study.csv.
#include <cstddef>
#include <string>
#include <vector>

#include "tools/study/metric.hpp"
#include "tools/study/study_plan.hpp"

namespace efgsim {
namespace collect {
struct StudyData;
}

struct Pivot {
  enum class Cells { Value, Ratio, RelativeError };
  bool enabled = false;
  std::size_t row = 0, column = 0;  // indices into the plan's vary
  std::string rowName, columnName;  // as given in --pivot
  Cells cells = Cells::Value;
  std::string text, cellsText;  // the --pivot and --pivot-cells values
};

// --pivot ROW,COLUMN (each a varied setting: its --vary path or the last dotted parts of it,
// e.g. support for beam.cantilever.discretization.support) and --pivot-cells, checked against
// the plan before anything runs or is written. Empty pivot and cells: no pivot. Throws
// InputError naming the option and its value: not two settings, a setting not varied or
// matching two, the same setting twice, unknown cells, ratio of an rms: metric, cells without
// a pivot.
Pivot parsePivot(const std::string& pivot, const std::string& cells, const StudyPlan& plan,
                 const std::vector<Metric>& metrics);

// The `study --pivot` arguments that ask for p again (for the --collect hint of --plan).
std::string pivotArguments(const Pivot& p);

// pivot.md: the title, then per metric (and per combination of the other settings) a table.
std::string pivotTables(const collect::StudyData& s, const Pivot& p);

}  // namespace efgsim
