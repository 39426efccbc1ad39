#pragma once
// What the fault tests (tests/output_faults_test.cpp, tests/session_faults_test.cpp) check
// after a fault: the temporaries left, the files under final names, a history that must be a
// readable CSV of complete rows, and a small file system to fill.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace efgsim::test {

// $TMPDIR/efgsim-fault-NAME-PID, removed if it exists.
std::filesystem::path freshDir(const std::string& name);

// Files a run must never leave in `dir`: temporaries (all start with '.'), as paths relative
// to `dir`; with `below`, in every directory below it too.
std::vector<std::string> leftovers(const std::filesystem::path& dir, bool below = false);
// The names in `dir`, sorted (none if it is not a directory).
std::vector<std::string> filesIn(const std::filesystem::path& dir);

// A history that must be readable: a header, then rows with as many numbers, ending in '\n'.
struct History {
  std::size_t columns = 0;
  std::vector<double> t;
  std::string problem;  // empty if valid
};
History readHistory(const std::filesystem::path& p);

nlohmann::json readJson(const std::filesystem::path& p);  // throws if it is not whole JSON
bool has(const std::string& text, const std::string& part);

// A small tmpfs (root only; a test skips where mounting is not allowed).
struct SmallTmpfs {
  std::filesystem::path dir;
  bool mounted = false;
  SmallTmpfs(const std::filesystem::path& d, const std::string& size);
  ~SmallTmpfs();  // unmounts, then removes dir
  SmallTmpfs(const SmallTmpfs&) = delete;
  SmallTmpfs& operator=(const SmallTmpfs&) = delete;
};

}  // namespace efgsim::test
