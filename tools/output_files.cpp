#include "tools/output_files.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>

#include "tools/interrupt.hpp"

namespace efgsim {
namespace fs = std::filesystem;

void removeIfEmpty(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_directory(dir, ec) && fs::is_empty(dir, ec)) fs::remove(dir, ec);
}

bool prepareOutputDir(const fs::path& dir) {
  // A Ctrl-C here must not leave the probe file behind: it is honoured at the next check.
  DeferInterrupts defer;
  std::error_code ec;
  const bool existed = fs::exists(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) throw OutputError("cannot create output directory '" + dir.string() + "': " + ec.message());
  const fs::path probe = dir / (".efgsim-probe-" + std::to_string(::getpid()));
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f)
    throw OutputError("output directory '" + dir.string() + "' is not writable: " +
                      std::strerror(errno));
  std::fclose(f);
  fs::remove(probe, ec);
  return !existed;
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
  // All or nothing: if one rename fails, the files already renamed are removed again.
  for (std::size_t k = 0; k < staged_.size(); ++k) {
    std::error_code ec;
    fs::rename(staged_[k].first, staged_[k].second, ec);
    if (ec) {
      std::error_code ignore;
      for (std::size_t j = 0; j < k; ++j) fs::remove(staged_[j].second, ignore);
      throw OutputError("cannot rename to '" + staged_[k].second.string() + "': " + ec.message());
    }
  }
  staged_.clear();
}

}  // namespace efgsim
