#include "render/image_output.hpp"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <cstdlib>
#include <fstream>
#include <png.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "render/offscreen_gl.hpp"

namespace efgsim::render {
namespace fs = std::filesystem;

void writePng(const fs::path& path, int w, int h, const std::vector<std::uint8_t>& rgba, int level) {
  const fs::path tmp = path.parent_path() / ("." + path.filename().string() + ".tmp");
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw RenderError("cannot create " + tmp.string() + ": " + std::strerror(errno));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    const int err = errno;  // libpng's "Write Error" comes from a failed fwrite
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    std::error_code ec;
    fs::remove(tmp, ec);
    throw RenderError("cannot write " + path.string() + (err ? std::string(": ") + std::strerror(err) : ""));
  }
  png_init_io(png, f);
  // Level 2 with the UP filter: measured 8 ms per 1280x720 frame, a third of the default's cost.
  png_set_compression_level(png, level);
  png_set_filter(png, 0, PNG_FILTER_UP);
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), 8,
               PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = h - 1; y >= 0; --y)  // top row first in the file
    png_write_row(png, const_cast<png_bytep>(rgba.data() + static_cast<std::size_t>(y) * w * 4));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  const bool ok = std::fflush(f) == 0;
  const int err = errno;
  std::error_code ec;
  if (std::fclose(f) != 0 || !ok) {
    fs::remove(tmp, ec);
    throw RenderError("cannot write " + path.string() + ": " + std::strerror(ok ? errno : err));
  }
  // A failed rename is an output error like any other (not a filesystem_error escaping).
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw RenderError("cannot rename to " + path.string() + ": " + ec.message());
  }
}

std::string findOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::stringstream ss(path);
  for (std::string dir; std::getline(ss, dir, ':');) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return {};
}

Mp4Writer::Mp4Writer(const fs::path& out, int w, int h, double fps) : out_(out), w_(w), h_(h) {
  const std::string ffmpeg = findOnPath("ffmpeg");
  if (ffmpeg.empty()) throw RenderError("ffmpeg is not on PATH (apt-get install ffmpeg)");
  tmp_ = out.parent_path() / ("." + out.stem().string() + ".partial.mp4");
  log_ = out.parent_path() / ("." + out.stem().string() + ".ffmpeg.log");
  std::ostringstream cmd;
  // ffmpeg runs in a session of its own (setsid): Ctrl-C in the terminal reaches efgsim, which
  // then closes the pipe so that ffmpeg finishes a playable movie with the frames so far.
  // -xerror: without it ffmpeg exits 0 when the trailer cannot be written (a full disk, a
  // file-size limit) and leaves a movie without its index (docs/reliability.md).
  cmd << "exec setsid -w '" << ffmpeg << "' -nostdin -hide_banner -loglevel error -xerror -y -f rawvideo -pix_fmt rgba -s " << w
      // One encoding thread: the other core draws the next frames (measured: the pipeline's
      // throughput is the same with two, see docs/results/performance.md).
      << "x" << h << " -r " << fps << " -i - -c:v libx264 -preset veryfast -crf 20 -threads 1"
      << " -pix_fmt yuv420p -movflags +faststart '" << tmp_.string() << "' 2> '" << log_.string() << "'";
  std::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg is an error here, not a signal
  pipe_ = ::popen(cmd.str().c_str(), "w");
  if (!pipe_) throw RenderError("cannot start ffmpeg");
}

void Mp4Writer::fail(const std::string& what) {
  std::string log;
  if (std::ifstream in(log_); in) log.assign(std::istreambuf_iterator<char>(in), {});
  std::error_code ec;
  fs::remove(tmp_, ec);
  fs::remove(log_, ec);
  throw RenderError(what + (log.empty() ? "" : ": ffmpeg said:\n" + log));
}

void Mp4Writer::write(const std::vector<std::uint8_t>& rgba) {
  // Top row first for ffmpeg: the rows are written in reverse (no copy, no filter).
  const std::size_t row = static_cast<std::size_t>(w_) * 4;
  bool ok = rgba.size() == row * static_cast<std::size_t>(h_);
  for (int y = h_ - 1; ok && y >= 0; --y)
    ok = std::fwrite(rgba.data() + static_cast<std::size_t>(y) * row, 1, row, pipe_) == row;
  if (!ok) {
    ::pclose(pipe_);
    pipe_ = nullptr;
    fail("ffmpeg stopped reading frames");
  }
  ++frames_;
}

void Mp4Writer::finish() {
  const int status = ::pclose(pipe_);
  pipe_ = nullptr;
  if (status != 0)
    fail(WIFEXITED(status) ? "ffmpeg failed (exit status " + std::to_string(WEXITSTATUS(status)) + ")"
                           : "ffmpeg was killed (signal " + std::to_string(WTERMSIG(status)) + ")");
  // At -loglevel error anything ffmpeg says is an error; a movie it complained about is not
  // kept even if it exited 0.
  std::error_code ec;
  if (fs::file_size(log_, ec) > 0 && !ec) fail("ffmpeg reported an error");
  fs::remove(log_, ec);
  fs::rename(tmp_, out_, ec);
  if (ec) fail("cannot rename the movie to " + out_.string());
}

Mp4Writer::~Mp4Writer() {
  if (!pipe_) return;
  ::pclose(pipe_);
  std::error_code ec;
  fs::remove(tmp_, ec);
  fs::remove(log_, ec);
}

}  // namespace efgsim::render
