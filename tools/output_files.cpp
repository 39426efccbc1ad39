#include "tools/output_files.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>

namespace efgsim {
namespace fs = std::filesystem;

void prepareOutputDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputError("cannot create output directory '" + dir.string() + "': " + ec.message());
  const fs::path probe = dir / (".efgsim-probe-" + std::to_string(::getpid()));
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f)
    throw OutputError("output directory '" + dir.string() + "' is not writable: " +
                      std::strerror(errno));
  std::fclose(f);
  fs::remove(probe, ec);
}

StagedOutput::~StagedOutput() {
  std::error_code ec;
  for (const auto& [tmp, fin] : staged_) fs::remove(tmp, ec);
}

void StagedOutput::add(const std::string& name, const std::string& content) {
  const fs::path fin = dir_ / name;
  const fs::path tmp = dir_ / ("." + name + ".tmp-" + std::to_string(::getpid()));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw OutputError("cannot create '" + tmp.string() + "': " + std::strerror(errno));
  staged_.emplace_back(tmp, fin);
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size() &&
                  std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const int err = errno;
  if (std::fclose(f) != 0 || !ok)
    throw OutputError("cannot write '" + fin.string() + "': " + std::strerror(ok ? errno : err));
}

void StagedOutput::commit() {
  for (const auto& [tmp, fin] : staged_) {
    std::error_code ec;
    fs::rename(tmp, fin, ec);
    if (ec) throw OutputError("cannot rename to '" + fin.string() + "': " + ec.message());
  }
  staged_.clear();
}

}  // namespace efgsim
