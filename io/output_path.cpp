#include "io/output_path.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>
#include <system_error>

namespace efgsim::io {
namespace fs = std::filesystem;
namespace {

constexpr int kMaxLinks = 40;  // as the kernel's limit for one path (ELOOP)

// Appended rather than "'" + s: GCC 12 warns falsely on the latter (-Wrestrict, bug 105651).
std::string quoted(const fs::path& p) {
  std::string q(1, '\'');
  q.append(p.string()).push_back('\'');
  return q;
}

// "'out/x.png'", or "'out/x.png' (a symlink to 'out/y.png')".
std::string describe(const fs::path& given, const fs::path& target) {
  return given == target ? quoted(given) : quoted(given) + " (a symlink to " + quoted(target) + ")";
}

std::string kind(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISLNK(m)) return "a symlink";
  if (S_ISREG(m)) return "a file";
  return "of an unknown kind";
}

// Where `path` ends after following its symlinks: the final name, and whether it exists (then
// st is its lstat). err is the errno of a failed lstat or readlink other than ENOENT.
struct Followed {
  fs::path name;
  bool exists = false;
  struct stat st {};
  int err = 0;
};

Followed follow(const fs::path& path) {
  Followed f;
  f.name = path;
  for (int hops = 0;; ++hops) {
    if (::lstat(f.name.c_str(), &f.st) != 0) {
      f.err = errno == ENOENT ? 0 : errno;
      return f;
    }
    if (!S_ISLNK(f.st.st_mode)) {
      f.exists = true;
      return f;
    }
    if (hops == kMaxLinks) {
      f.err = ELOOP;
      return f;
    }
    std::error_code ec;
    const fs::path link = fs::read_symlink(f.name, ec);
    if (ec) {
      f.err = ec.value();
      return f;
    }
    // A relative link is relative to the directory that holds it.
    f.name = link.is_absolute() ? link : f.name.parent_path() / link;
  }
}

fs::path directoryOf(const fs::path& file) {
  return file.parent_path().empty() ? fs::path(".") : file.parent_path();
}

// A new file next to `target` that no one else named: O_EXCL, so that a name planted in its
// place (a symlink, a FIFO) is never opened. fd is -1 and err set on failure.
TempFile openExclusive(const fs::path& target, const std::string& tag, int& err) {
  static std::atomic<unsigned> counter{0};
  const std::string name = target.filename().string();
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string suffix(1, '.');
    suffix.append(tag).append(1, '-').append(std::to_string(::getpid()));
    suffix.append(1, '-').append(std::to_string(counter++));
    // "." + name + suffix must fit one directory entry: the name is cut, not the suffix.
    const std::size_t room = NAME_MAX > 1 + suffix.size() ? NAME_MAX - 1 - suffix.size() : 0;
    TempFile t;
    std::string entry(1, '.');
    entry.append(name, 0, room).append(suffix);
    t.path = target.parent_path() / entry;
    t.fd = ::open(t.path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (t.fd >= 0) return t;
    err = errno;
    if (err != EEXIST) return t;
  }
  return {};
}

}  // namespace

fs::path outputTarget(const fs::path& path) {
  if (path.empty()) throw OutputError("an empty output file name");
  const Followed f = follow(path);
  if (f.err)
    throw OutputError("cannot write " + describe(path, f.name) + ": " + std::strerror(f.err));
  if (f.exists && !S_ISREG(f.st.st_mode))
    throw OutputError("cannot write " + describe(path, f.name) + ": it is " + kind(f.st.st_mode) +
                      "; an output replaces only a regular file");
  if (!f.exists) {
    const fs::path name = f.name.filename();
    if (name.empty() || name == "." || name == "..")
      throw OutputError("cannot write " + describe(path, f.name) + ": it names no file");
    const fs::path dir = directoryOf(f.name);
    struct stat st {};
    if (::stat(dir.c_str(), &st) != 0)
      throw OutputError(
          "cannot write " + describe(path, f.name) + ": directory " + quoted(dir) +
          (errno == ENOENT ? " does not exist" : std::string(": ") + std::strerror(errno)));
    if (!S_ISDIR(st.st_mode))
      throw OutputError("cannot write " + describe(path, f.name) + ": " + quoted(dir) +
                        " is not a directory");
  }
  return f.name;
}

void checkTarget(const fs::path& target) {
  struct stat st {};
  if (::lstat(target.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw OutputError("cannot write " + quoted(target) + ": " + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode))
    throw OutputError("cannot write " + quoted(target) + ": it is now " + kind(st.st_mode) +
                      "; an output replaces only a regular file");
}

TempFile createTemporary(const fs::path& target, const std::string& tag) {
  int err = 0;
  TempFile t = openExclusive(target, tag, err);
  if (t.fd < 0)
    throw OutputError("cannot create " + quoted(t.path.empty() ? target : t.path) + ": " +
                      std::strerror(err));
  return t;
}

void commitTemporary(const fs::path& tmp, const fs::path& target) {
  try {
    checkTarget(target);
  } catch (const OutputError&) {
    ::unlink(tmp.c_str());
    throw;
  }
  if (::rename(tmp.c_str(), target.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw OutputError("cannot rename to " + quoted(target) + ": " + std::strerror(err));
  }
}

bool prepareDirectory(const fs::path& dir) {
  if (dir.empty()) throw OutputError("an empty output directory name");
  const Followed f = follow(dir);
  const std::string named = "output directory " + describe(dir, f.name);
  if (f.err) throw OutputError("cannot create " + named + ": " + std::strerror(f.err));
  if (f.exists && !S_ISDIR(f.st.st_mode))
    throw OutputError(named + " is " + kind(f.st.st_mode) + ", not a directory");
  if (!f.exists) {
    std::error_code ec;
    fs::create_directories(f.name, ec);
    if (ec) throw OutputError("cannot create " + named + ": " + ec.message());
  }
  int err = 0;
  const TempFile probe = openExclusive(f.name / "efgsim-probe", "probe", err);
  if (probe.fd < 0) throw OutputError(named + " is not writable: " + std::strerror(err));
  ::close(probe.fd);
  ::unlink(probe.path.c_str());
  return !f.exists;
}

}  // namespace efgsim::io
