#pragma once
// `efgsim study`: the cross product of --vary settings of a scene, each case measuring the
// metrics and its cost, run in parallel processes (--jobs), printed as self-contained commands
// for a cluster (--plan), or run one by one (--only K); `--collect DIR` merges the results.
#include <string>
#include <vector>

namespace efgsim {

struct StudyOptions {
  std::string scene;
  std::vector<std::string> vary, metrics, sets;
  std::string reference;  // empty: auto
  int jobs = 1;
  std::string out;
  bool plan = false;
  long only = kNoCase;  // --only K
  static constexpr long kNoCase = -9223372036854775807L - 1;
  std::string collect;
  bool plots = true;
  std::string pivot, pivotCells;  // --pivot ROW,COLUMN, --pivot-cells (study_pivot.hpp)
};

// Exit status: 0 done, 1 an output could not be written, 2 bad input, 130 interrupted.
int runStudy(const StudyOptions& o);

}  // namespace efgsim
