#pragma once
// history.csv written as the run goes, under a temporary name, and renamed when the run ends
// (also when it fails: the rows up to the failure are complete and valid). If the file cannot
// be written (a full disk, a file-size limit), the rows already on disk are kept: the file is
// cut back to its last complete row and still renamed, and error() says what happened.
#include <filesystem>
#include <string>
#include <vector>

#include "engine/dynamics.hpp"
#include "engine/observables.hpp"

namespace efgsim {

class HistoryWriter {
 public:
  HistoryWriter(const std::filesystem::path& dir, const Model& model);  // throws OutputError
  ~HistoryWriter();  // removes the temporary if finish() was not reached
  HistoryWriter(const HistoryWriter&) = delete;
  HistoryWriter& operator=(const HistoryWriter&) = delete;

  // Appends a row; false once the file could not be written (later rows are dropped).
  bool row(const State& s, const Observables& o);
  // Flushes, syncs and renames to history.csv, which then holds only complete rows (none at
  // all, and no file, if not even the header reached the disk). Throws OutputError if the
  // rename fails; a write failure is reported by ok() and error() instead.
  void finish();
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }  // "cannot write 'DIR/history.csv': ..."
  long rows() const { return rows_; }                  // complete rows in the file
  double lastTime() const { return lastT_; }           // t of the last complete row
  const std::filesystem::path& path() const { return final_; }

  static std::vector<std::string> columns(const Model& model);
  // The row's values, in the order of columns().
  static std::vector<double> values(const State& s, const Observables& o);

 private:
  bool flush();
  void fail(const std::string& why);
  std::filesystem::path tmp_, final_, target_;  // target_: where final_ points
  int fd_ = -1;
  std::string buffer_;           // whole rows not yet written
  std::vector<double> bufferT_;  // their times
  long long onDisk_ = 0;         // bytes in the file, always at a row boundary
  bool headerOnDisk_ = false;
  long rows_ = 0;
  double lastT_ = 0.0;
  std::string error_;
};

}  // namespace efgsim
