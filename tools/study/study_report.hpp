#pragma once
// `study --collect`: merges the case results of a study into DIR/study.csv, DIR/study.md
// (the table, observed orders of convergence, the cheapest case reaching 1 %, 0.1 % and
// 0.01 % error, the Pareto front) and gnuplot charts: error against cost (Pareto) and error
// against refinement per varied setting; with --pivot, DIR/pivot.md (study_pivot.hpp). All
// files appear together or not at all.
#include <string>

namespace efgsim {

struct CollectOptions {
  std::string dir;
  std::string reference;  // overrides the plan's (auto | closed | finest | case:K | FILE)
  bool plots = true;
  std::string pivot, pivotCells;  // --pivot ROW,COLUMN, --pivot-cells (tools/study/study_pivot.hpp)
};

// Returns the exit status (0, or 2 when cases are missing); throws InputError (the
// command line, study.json, the case results), SceneError (the scene), OutputError.
int collectStudy(const CollectOptions& o);

// Path of gnuplot on PATH, or empty.
std::string findGnuplot();

}  // namespace efgsim
