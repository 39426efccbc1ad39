#pragma once
// Frames to files: PNG (libpng) and movies through ffmpeg (raw frames on a pipe: yuv420p
// converted here for MP4 (libx264, +faststart) and WebM (VP9), RGBA for GIF; render/movie_format).
// ffmpeg is started with an argument vector, never through a shell, and writes to a file
// descriptor, never to a name it could read as a protocol. Where a file goes (a symlink's target;
// never over a FIFO, device or directory) is io/output_path: files are written under an exclusive
// temporary name next to it and renamed when complete; a failed movie is removed and ffmpeg's own
// error output is shown.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sys/types.h>
#include <string>
#include <vector>

#include "render/movie_format.hpp"

namespace efgsim::render {

// Writes an RGBA image (bottom row first, as OpenGL reads it) to path via a temporary file;
// throws RenderError.
void writePng(const std::filesystem::path& path, int w, int h,
              const std::vector<std::uint8_t>& rgba, int level = 2);

// The full path of an executable found on PATH, or empty.
std::string findOnPath(const std::string& name);

class MovieWriter {
 public:
  // Refuses an odd width or height for an MP4 (libx264's yuv420p halves both), a missing
  // ffmpeg and an output that is not absent or a regular file; throws RenderError.
  MovieWriter(const std::filesystem::path& out, int w, int h, double fps,
              MovieFormat format = MovieFormat::Mp4);
  ~MovieWriter();  // without finish(): kills ffmpeg and removes the partial file
  MovieWriter(const MovieWriter&) = delete;
  MovieWriter& operator=(const MovieWriter&) = delete;
  // One RGBA frame, bottom row first; throws RenderError (ffmpeg failed).
  void write(const std::vector<std::uint8_t>& rgba);
  void finish();  // waits, checks, renames
  long frames() const { return frames_; }

 private:
  void start(const std::string& ffmpeg, int movieFd, double fps, MovieFormat format);
  int reap();  // waits for ffmpeg; its wait status
  [[noreturn]] void fail(const std::string& what);
  std::filesystem::path out_, target_, tmp_;  // as given, where it points, the partial movie
  std::FILE* pipe_ = nullptr;                 // ffmpeg's stdin
  pid_t pid_ = -1;
  int logFd_ = -1;  // ffmpeg's stderr: an unlinked file, read back on failure
  long frames_ = 0;
  int w_ = 0, h_ = 0;
  bool yuv_ = false;                  // frames go to ffmpeg as yuv420p (MP4, WebM)
  std::vector<std::uint8_t> yuv420_;  // one converted frame
};

}  // namespace efgsim::render
