#pragma once
// What a study measures in each case (--metric):
//   COLUMN@T       a history column at time T, e.g. spaghetti.end.x@2.5 (the steps land on T)
//   rms:COLUMN     a column over the whole run, sampled at kRmsIntervals + 1 times; its error
//                  is the RMS of the difference to the reference, relative to the reference's RMS
//   contactN       the start time of the N-th end-stop engagement, e.g. contact1
//   COLUMN         static scenes: a beam-end value, BEAM.start|end.u|v|phi
#include <string>
#include <vector>

namespace efgsim {

inline constexpr int kRmsIntervals = 200;

struct Metric {
  enum class Kind { ColumnAt, Rms, Contact, Static } kind = Kind::ColumnAt;
  std::string text;    // as given
  std::string column;  // ColumnAt, Rms, Static
  double t = 0.0;      // ColumnAt [time]
  int contact = 0;     // Contact: 1-based
  // Throws InputError naming --metric.
  static Metric parse(const std::string& text);
};

// The static probe columns of these beams: BEAM.start|end.u|v|phi.
std::vector<std::string> staticColumns(const std::vector<std::string>& beamNames);

}  // namespace efgsim
