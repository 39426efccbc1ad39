#pragma once
// Frames to files: PNG (libpng) and MP4 through the ffmpeg command line (raw RGBA frames on a
// pipe, libx264, yuv420p, +faststart). Files are written under a temporary name and renamed
// when complete; a failed movie is removed and ffmpeg's own error output is shown.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace efgsim::render {

// Writes an RGBA image (bottom row first, as OpenGL reads it) to path via a temporary file;
// throws RenderError.
void writePng(const std::filesystem::path& path, int w, int h, const std::vector<std::uint8_t>& rgba,
              int level = 2);

// The full path of an executable found on PATH, or empty.
std::string findOnPath(const std::string& name);

class Mp4Writer {
public:
  Mp4Writer(const std::filesystem::path& out, int w, int h, double fps);  // throws RenderError
  ~Mp4Writer();  // without finish(): kills ffmpeg and removes the partial file
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;
  // One RGBA frame, bottom row first; throws RenderError (ffmpeg failed).
  void write(const std::vector<std::uint8_t>& rgba);
  void finish();                                       // waits, checks, renames
  long frames() const { return frames_; }

private:
  void fail(const std::string& what);
  std::filesystem::path out_, tmp_, log_;
  std::FILE* pipe_ = nullptr;
  long frames_ = 0;
  int w_ = 0, h_ = 0;
};

}  // namespace efgsim::render
