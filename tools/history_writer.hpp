#pragma once
// history.csv written as the run goes, under a temporary name, and renamed when the run ends
// (also when it fails: the rows up to the failure are complete and valid).
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/dynamics.hpp"
#include "engine/observables.hpp"

namespace efgsim {

class HistoryWriter {
public:
  HistoryWriter(const std::filesystem::path& dir, const Model& model);
  ~HistoryWriter();  // removes the temporary if finish() was not reached
  HistoryWriter(const HistoryWriter&) = delete;
  HistoryWriter& operator=(const HistoryWriter&) = delete;

  void row(const State& s, const Observables& o);
  // Flushes, syncs and renames to history.csv; throws OutputError.
  void finish();
  long rows() const { return rows_; }

  static std::vector<std::string> columns(const Model& model);
  // The row's values, in the order of columns().
  static std::vector<double> values(const State& s, const Observables& o);

private:
  std::filesystem::path tmp_, final_;
  std::FILE* f_ = nullptr;
  long rows_ = 0;
};

}  // namespace efgsim
