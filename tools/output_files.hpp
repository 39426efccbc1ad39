#pragma once
// Output files that are complete or absent: every file of a result is first written under a
// temporary name in its directory and renamed only when all of them are complete.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace efgsim {

struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Creates `dir` if needed and checks that files can be created in it. Returns true if it
// created the directory (so that a run that writes nothing can remove it again).
bool prepareOutputDir(const std::filesystem::path& dir);
// Removes `dir` if it is empty (after a failed run that created it).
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
  // renamed to dir/name with the others.
  void adopt(const std::filesystem::path& file, const std::string& name) { staged_.emplace_back(file, dir_ / name); }
  // Renames all temporaries to their final names.
  void commit();

private:
  std::filesystem::path dir_;
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // tmp, final
};

}  // namespace efgsim
