#include "render/image_output.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <fcntl.h>
#include <png.h>
#include <spawn.h>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "io/output_path.hpp"
#include "render/offscreen_gl.hpp"
#include "render/yuv420.hpp"

extern char** environ;

namespace efgsim::render {
namespace fs = std::filesystem;

namespace {

// The io/ rule's refusals as this library's error.
template <class F>
auto guarded(F f) {
  try {
    return f();
  } catch (const OutputError& e) {
    throw RenderError(e.what());
  }
}

// A copy of fd at 10 or above, close-on-exec (so that it collides with none of ffmpeg's
// 0 to 3); closes fd. -1 on failure.
int highFd(int fd) {
  const int high = ::fcntl(fd, F_DUPFD_CLOEXEC, 10);
  ::close(fd);
  return high;
}

// libpng's default handlers print "libpng error: ..." to stderr before jumping; efgsim's own
// message names the file and the system's reason instead, with libpng's text only when there
// is no such reason. The error pointer is a char[128] for that text.
extern "C" void onPngWriteError(png_structp png, png_const_charp msg) {
  std::snprintf(static_cast<char*>(png_get_error_ptr(png)), 128, "%s", msg);
  png_longjmp(png, 1);
}

extern "C" void onPngWriteWarning(png_structp, png_const_charp) {}

}  // namespace

void writePng(const fs::path& path, int w, int h, const std::vector<std::uint8_t>& rgba,
              int level) {
  const fs::path target = guarded([&] { return io::outputTarget(path); });
  const io::TempFile tmp = guarded([&] { return io::createTemporary(target, "tmp"); });
  std::FILE* f = ::fdopen(tmp.fd, "wb");
  if (!f) {
    const int err = errno;
    ::close(tmp.fd);
    ::unlink(tmp.path.c_str());
    throw RenderError("cannot write " + path.string() + ": " + std::strerror(err));
  }
  char pngMessage[128] = "";
  errno = 0;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, pngMessage, onPngWriteError,
                                            onPngWriteWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    const int err = errno;  // libpng's "Write Error" comes from a failed fwrite
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    ::unlink(tmp.path.c_str());
    throw RenderError("cannot write " + path.string() +
                      (err             ? std::string(": ") + std::strerror(err)
                       : pngMessage[0] ? std::string(": libpng: ") + pngMessage
                                       : std::string()));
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
  if (std::fclose(f) != 0 || !ok) {
    const int closeErr = errno;
    ::unlink(tmp.path.c_str());
    throw RenderError("cannot write " + path.string() + ": " + std::strerror(ok ? closeErr : err));
  }
  // A failed check or rename is an output error like any other (the temporary is removed).
  guarded([&] { io::commitTemporary(tmp.path, target); });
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

MovieWriter::MovieWriter(const fs::path& out, int w, int h, double fps, MovieFormat format)
    : out_(out), w_(w), h_(h) {
  const MovieFormatInfo& info = movieFormatInfo(format);
  if (info.evenSize && (w % 2 != 0 || h % 2 != 0))
    throw RenderError("an MP4 needs an even width and height (yuv420p), not " + std::to_string(w) +
                      "x" + std::to_string(h));
  const std::string ffmpeg = findOnPath("ffmpeg");
  if (ffmpeg.empty()) throw RenderError("ffmpeg is not on PATH (apt-get install ffmpeg)");
  target_ = guarded([&] { return io::outputTarget(out); });
  const io::TempFile movie = guarded(
      [&] { return io::createTemporary(target_, std::string("partial") + info.extension); });
  tmp_ = movie.path;
  // ffmpeg's messages go to a file that has no name: nothing to leave behind.
  const io::TempFile log = [&] {
    try {
      return io::createTemporary(target_, "ffmpeg-log");
    } catch (const OutputError& e) {
      ::close(movie.fd);
      ::unlink(tmp_.c_str());
      throw RenderError(e.what());
    }
  }();
  ::unlink(log.path.c_str());
  logFd_ = highFd(log.fd);
  start(ffmpeg, highFd(movie.fd), fps, format);
}

void MovieWriter::start(const std::string& ffmpeg, int movieFd, double fps, MovieFormat format) {
  int fds[2] = {-1, -1};
  if (movieFd < 0 || logFd_ < 0 || ::pipe2(fds, O_CLOEXEC) != 0) {
    const int err = errno;
    if (movieFd >= 0) ::close(movieFd);
    ::unlink(tmp_.c_str());
    throw RenderError("cannot start ffmpeg: " + std::string(std::strerror(err)));
  }
  // A 1 MiB pipe instead of Linux's 64 KiB: a 1280x720 RGBA frame (3.7 MB) passes in 4 writes
  // and reads, not 57, so the writer and ffmpeg switch less often. Best effort: an
  // unprivileged limit below it (/proc/sys/fs/pipe-max-size) leaves the default.
  (void)::fcntl(fds[1], F_SETPIPE_SZ, 1 << 20);
  const int readEnd = highFd(fds[0]);
  std::ostringstream size, rate;
  size << w_ << "x" << h_;
  rate << fps;
  // -xerror: without it ffmpeg exits 0 when the trailer cannot be written (a full disk, a
  // file-size limit) and leaves a movie without its index (docs/reliability.md). The movie is
  // fd 3, reopened by ffmpeg through /proc (file: so that no name is read as a protocol): a
  // regular file, seekable, so +faststart (MP4) and the cues and duration (WebM) are written
  // as for a named file; the muxer is named (-f), never guessed from a name.
  // MP4 and WebM are encoded from yuv420p, converted on this side (render/yuv420.hpp); GIF's
  // palette is made from the RGBA frames.
  yuv_ = format != MovieFormat::Gif;
  if (yuv_) yuv420_.resize(yuv420Size(w_, h_));
  const std::string pixFmt = yuv_ ? "yuv420p" : "rgba";
  std::vector<std::string> args{ffmpeg,    "-nostdin", "-hide_banner", "-loglevel", "error",
                                "-xerror", "-y",       "-f",           "rawvideo",  "-pix_fmt",
                                pixFmt,    "-s",       size.str(),     "-r",        rate.str(),
                                "-i",      "-"};
  for (std::string& a : encodeArguments(format)) args.push_back(std::move(a));
  args.emplace_back("file:/proc/self/fd/3");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, readEnd, STDIN_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, logFd_, STDERR_FILENO);
  posix_spawn_file_actions_adddup2(&fa, movieFd, 3);
  // A session of its own (setsid): Ctrl-C in the terminal reaches efgsim only, which then
  // closes the pipe so that ffmpeg finishes a playable movie with the frames so far.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSID | POSIX_SPAWN_SETSIGMASK);
  std::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg is an error here, not a signal
  const int err = posix_spawn(&pid_, ffmpeg.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  ::close(readEnd);
  ::close(movieFd);
  if (err != 0) {
    pid_ = -1;
    ::close(fds[1]);
    ::unlink(tmp_.c_str());
    throw RenderError("cannot start " + ffmpeg + ": " + std::strerror(err));
  }
  pipe_ = ::fdopen(fds[1], "w");
  if (!pipe_) {
    ::close(fds[1]);
    reap();
    fail("cannot write to ffmpeg");
  }
}

int MovieWriter::reap() {
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  return status;
}

void MovieWriter::fail(const std::string& what) {
  std::string log;
  char buf[4096];
  off_t at = 0;
  for (ssize_t n; (n = ::pread(logFd_, buf, sizeof buf, at)) > 0 && log.size() < 65536; at += n)
    log.append(buf, static_cast<std::size_t>(n));
  ::unlink(tmp_.c_str());
  throw RenderError(what + (log.empty() ? "" : ": ffmpeg said:\n" + log));
}

void MovieWriter::write(const std::vector<std::uint8_t>& rgba) {
  // Top row first for ffmpeg: the rows are written in reverse (no copy, no filter), or
  // converted top row first into yuv420p.
  const std::size_t row = static_cast<std::size_t>(w_) * 4;
  bool ok = rgba.size() == row * static_cast<std::size_t>(h_);
  if (ok && yuv_) {
    rgbaToYuv420(rgba.data(), w_, h_, yuv420_.data());
    ok = std::fwrite(yuv420_.data(), 1, yuv420_.size(), pipe_) == yuv420_.size();
  } else {
    for (int y = h_ - 1; ok && y >= 0; --y)
      ok = std::fwrite(rgba.data() + static_cast<std::size_t>(y) * row, 1, row, pipe_) == row;
  }
  if (!ok) {
    std::fclose(pipe_);
    pipe_ = nullptr;
    reap();
    fail("ffmpeg stopped reading frames");
  }
  ++frames_;
}

void MovieWriter::finish() {
  const bool flushed = std::fclose(pipe_) == 0;
  pipe_ = nullptr;
  const int status = reap();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    fail(WIFEXITED(status)
             ? "ffmpeg failed (exit status " + std::to_string(WEXITSTATUS(status)) + ")"
             : "ffmpeg was killed (signal " + std::to_string(WTERMSIG(status)) + ")");
  if (!flushed) fail("ffmpeg stopped reading frames");
  // At -loglevel error anything ffmpeg says is an error; a movie it complained about is not
  // kept even if it exited 0.
  struct stat st {};
  if (::fstat(logFd_, &st) == 0 && st.st_size > 0) fail("ffmpeg reported an error");
  guarded([&] { io::commitTemporary(tmp_, target_); });
}

MovieWriter::~MovieWriter() {
  if (pipe_) std::fclose(pipe_);
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    reap();
    ::unlink(tmp_.c_str());
  }
  if (logFd_ >= 0) ::close(logFd_);
}

}  // namespace efgsim::render
