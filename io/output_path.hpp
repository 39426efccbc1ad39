#pragma once
// Where an output goes (docs/reliability.md, "Outputs"): one rule for every file efgsim writes
// (run, render, inspect save and snap, compare --diff, study). efgsim runs as root and writes
// where it is told, so an output name may be a symlink, a FIFO, a device, a directory, or too
// long. Every output is written under a temporary name next to its final file and renamed when
// complete. The final file is
//  - the name itself if it is absent or a regular file;
//  - for a symlink (or a chain of them) its final target, by the same rule; the link stays;
//  - refused otherwise (a directory, FIFO, device, socket), with a message naming the path:
//    an output never replaces what is not a regular file.
// Temporaries are created with O_CREAT | O_EXCL (never through a name planted in their place)
// and are cut to fit NAME_MAX. The target is checked again right before the rename; a special
// file put there between that check and rename(2) is still replaced (rename is atomic, the
// window is one system call): the rule holds against mistakes, not against a racing root.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace efgsim {

// An output that cannot be written (exit status 1); the message names the path.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

namespace io {

// The file that writing `path` replaces (see above); its directory exists. Throws OutputError.
std::filesystem::path outputTarget(const std::filesystem::path& path);

// Throws OutputError unless `target` is absent or a regular file (right before the rename).
void checkTarget(const std::filesystem::path& target);

// A new, empty temporary file next to `target`: "." + name + "." + tag + "-PID-N" (the name
// cut so that it fits NAME_MAX), mode 0666 & ~umask, opened O_RDWR | O_CLOEXEC. Throws
// OutputError. The caller closes fd and renames or removes path.
struct TempFile {
  std::filesystem::path path;
  int fd = -1;
};
TempFile createTemporary(const std::filesystem::path& target, const std::string& tag);

// checkTarget(target), then renames tmp to target; on any failure removes tmp and throws.
void commitTemporary(const std::filesystem::path& tmp, const std::filesystem::path& target);

// An output directory: `dir`, or a symlink's final target, created with its parents if absent;
// refused if it exists and is not a directory; checked for writability with an exclusive probe
// file. Returns true if it created the directory. Throws OutputError.
bool prepareDirectory(const std::filesystem::path& dir);

}  // namespace io
}  // namespace efgsim
