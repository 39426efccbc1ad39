#include "tools/common/output_files.hpp"

#include <cerrno>
#include <cstring>
#include <unistd.h>

#include "tools/common/interrupt.hpp"

namespace efgsim {
namespace fs = std::filesystem;

void removeIfEmpty(const fs::path& dir) {
  // The directory that prepareOutputDir made: a symlink's target, not the link, which stays.
  std::error_code ec;
  const fs::path real = fs::canonical(dir, ec);
  if (!ec && fs::is_directory(real, ec) && fs::is_empty(real, ec)) fs::remove(real, ec);
}

bool prepareOutputDir(const fs::path& dir) {
  // A Ctrl-C here must not leave the probe file behind: it is honoured at the next check.
  DeferInterrupts defer;
  return io::prepareDirectory(dir);
}

StagedOutput::~StagedOutput() {
  std::error_code ec;
  for (const auto& [tmp, fin] : staged_) fs::remove(tmp, ec);
}

void StagedOutput::add(const std::string& name, const std::string& content) {
  const fs::path target = io::outputTarget(dir_ / name);
  const io::TempFile tmp = io::createTemporary(target, "tmp");
  staged_.emplace_back(tmp.path, target);
  std::size_t done = 0;
  int err = 0;
  while (done < content.size() && err == 0) {
    const ssize_t n = ::write(tmp.fd, content.data() + done, content.size() - done);
    if (n > 0)
      done += static_cast<std::size_t>(n);
    else if (n == 0)
      err = ENOSPC;
    else if (errno != EINTR)
      err = errno;
  }
  if (err == 0 && ::fsync(tmp.fd) != 0) err = errno;
  if (::close(tmp.fd) != 0 && err == 0) err = errno;
  if (err)
    throw OutputError("cannot write '" + (dir_ / name).string() + "': " + std::strerror(err));
}

void StagedOutput::adopt(const fs::path& file, const std::string& name) {
  try {
    staged_.emplace_back(file, io::outputTarget(dir_ / name));
  } catch (const OutputError&) {
    std::error_code ec;
    fs::remove(file, ec);
    throw;
  }
}

void StagedOutput::commit() {
  // Nothing is renamed if one final name is no longer a regular file or absent.
  for (const auto& [tmp, target] : staged_) io::checkTarget(target);
  // All or nothing: if one rename fails, the files already renamed are removed again.
  for (std::size_t k = 0; k < staged_.size(); ++k) {
    try {
      io::commitTemporary(staged_[k].first, staged_[k].second);
    } catch (const OutputError&) {
      std::error_code ignore;
      for (std::size_t j = 0; j < k; ++j) fs::remove(staged_[j].second, ignore);
      throw;
    }
  }
  staged_.clear();
}

}  // namespace efgsim
