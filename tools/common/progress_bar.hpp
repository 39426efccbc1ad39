#pragma once
// A one-line progress bar on stderr, only when stderr is a terminal.
#include <chrono>
#include <string>

namespace efgsim {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  // fraction in [0, 1]; `detail` is printed after the bar. Redraws at most 10 times a second.
  void update(double fraction, const std::string& detail);
  void done();   // ends the bar's line (if it drew one)
  void clear();  // erases the bar (if it drew one)
  bool enabled() const { return enabled_; }

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace efgsim
