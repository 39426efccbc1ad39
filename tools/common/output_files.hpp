#pragma once
// Output files that are complete or absent: every file of a result is first written under a
// temporary name next to its final file and renamed only when all of them are complete. Where
// a file goes (a symlink's target; never over a FIFO, device or directory) is io/output_path.
#include <filesystem>
#include <string>
#include <vector>

#include "io/output_path.hpp"  // OutputError

namespace efgsim {

// Creates `dir` (or a symlink's target) if needed, refuses anything but a directory and checks
// that files can be created in it (io::prepareDirectory). Returns true if it created the
// directory (so that a run that writes nothing can remove it again).
bool prepareOutputDir(const std::filesystem::path& dir);
// Removes `dir` (a symlink's target) if it is empty (after a failed run that created it).
void removeIfEmpty(const std::filesystem::path& dir);

class StagedOutput {
 public:
  explicit StagedOutput(std::filesystem::path dir) : dir_(std::move(dir)) {}
  ~StagedOutput();  // removes temporaries that were not committed
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;

  // Writes `content` to a temporary file for `name`; throws OutputError on any failure.
  void add(const std::string& name, const std::string& content);
  // Takes a complete file written elsewhere on the same file system (e.g. by gnuplot) to be
  // renamed to dir/name with the others (it is removed if it cannot be).
  void adopt(const std::filesystem::path& file, const std::string& name);
  // Checks every final name again, then renames all temporaries to them.
  void commit();

 private:
  std::filesystem::path dir_;
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // tmp, target
};

}  // namespace efgsim
