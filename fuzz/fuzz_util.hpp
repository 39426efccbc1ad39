#pragma once
// What the fuzz targets beside the scene loader's share: lines of an input, a private working
// directory for the files a target writes, and the size bound under which models are built.
#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "tools/scene/scene_loader.hpp"

namespace efgsim::fuzz {

inline void check(bool ok) {
  if (!ok) std::abort();
}

// The non-empty lines of s (a '\n' ends a line).
inline std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos <= s.size()) {
    const std::size_t nl = s.find('\n', pos);
    std::string line = s.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    if (!line.empty()) out.push_back(std::move(line));
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  return out;
}

// Models are built only while this small (every target that builds one): a scene within the
// documented limits may take seconds to tabulate, which is cost, not a bug.
inline bool small(const Scene& scene) {
  constexpr std::size_t kMaxNodes = 64, kMaxGaussPoints = 512;
  std::size_t nodes = 0, points = 0;
  for (const auto& b : scene.spec.beams) {
    nodes += b.disc.nodes.size();
    const std::size_t cells = b.disc.cells.empty() ? b.disc.nodes.size() : b.disc.cells.size();
    points += cells * static_cast<std::size_t>(std::max(b.disc.gauss, b.disc.reducedGauss));
  }
  return nodes <= kMaxNodes && points <= kMaxGaussPoints;
}

// A fresh directory of this process under the system's temporary directory, for the files an
// input names; removed at exit.
inline const std::filesystem::path& privateDir() {
  static std::filesystem::path dir;
  if (dir.empty()) {
    namespace fs = std::filesystem;
    std::string tmpl = (fs::temp_directory_path() / "efgsim-fuzz-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) std::abort();
    dir = tmpl;
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(dir, ec);
    });
  }
  return dir;
}

// Removes what an input wrote into privateDir().
inline void clearPrivateDir() {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(privateDir(), ec))
    std::filesystem::remove_all(e.path(), ec);
}

// While it lives, the current directory is privateDir() (relative file names of an input land
// there); the one before is restored after (libFuzzer reads its corpus by relative paths).
class InPrivateDir {
 public:
  InPrivateDir() : was_(std::filesystem::current_path()) {
    std::filesystem::current_path(privateDir());
  }
  ~InPrivateDir() {
    clearPrivateDir();
    std::filesystem::current_path(was_);
  }
  InPrivateDir(const InPrivateDir&) = delete;
  InPrivateDir& operator=(const InPrivateDir&) = delete;

 private:
  std::filesystem::path was_;
};

}  // namespace efgsim::fuzz
