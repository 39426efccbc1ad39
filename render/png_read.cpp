#include "render/png_read.hpp"

#include <fcntl.h>
#include <png.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>

#include "render/image_output.hpp"
#include "render/offscreen_gl.hpp"

namespace efgsim::render {
namespace {

// A deflate stream expands at most 1032:1 (a 258-byte match coded in 2 bits), so the file must
// hold at least 1/1032 of the image's bytes: a header that promises more is truncated.
constexpr std::uint64_t kMaxDeflateRatio = 1032;
// Largest ancillary chunk (iCCP, zTXt, ...) libpng may allocate, decompressed [bytes].
constexpr png_alloc_size_t kMaxChunkBytes = 16u << 20;

// The libpng state of one read; released on every path (libpng's errors longjmp back into
// the two functions below, which hold no C++ objects, and they return false).
struct PngFile {
  std::FILE* file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  char message[256] = "";
  char warning[256] = "";  // the last one: libpng says why an IHDR is invalid in a warning
  PngFile() = default;
  PngFile(const PngFile&) = delete;
  PngFile& operator=(const PngFile&) = delete;
  ~PngFile() {
    if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    if (file) std::fclose(file);
  }
};

extern "C" void onPngError(png_structp png, png_const_charp msg) {
  auto* f = static_cast<PngFile*>(png_get_error_ptr(png));
  std::snprintf(f->message, sizeof f->message, "%s", msg);
  png_longjmp(png, 1);
}

extern "C" void onPngWarning(png_structp png, png_const_charp msg) {
  auto* f = static_cast<PngFile*>(png_get_error_ptr(png));
  std::snprintf(f->warning, sizeof f->warning, "%s", msg);
}

// libpng's own reader says "Read Error" for both an early end and an I/O error.
extern "C" void onPngRead(png_structp png, png_bytep data, png_size_t length) {
  auto* f = static_cast<PngFile*>(png_get_io_ptr(png));
  if (std::fread(data, 1, length, f->file) == length) return;
  png_error(png, std::feof(f->file) ? "the file ends early" : std::strerror(errno));
}

struct Header {
  png_uint_32 width = 0, height = 0;
  std::uint64_t storedBits = 0;  // width * height * channels * bit depth, as stored
  std::size_t rowBytes = 0;      // after the transformations (4 * width if they worked)
  int channels = 0, bitDepth = 0;
};

// Asks for stored values as 8-bit RGBA (see readPng): no png_set_gamma / png_set_alpha_mode,
// so libpng converts no colour space.
void requestRgba8(png_structp png, png_infop info) {
  const int type = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
  const bool trns = png_get_valid(png, info, PNG_INFO_tRNS) != 0;
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (type == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (trns) png_set_tRNS_to_alpha(png);
  if (depth == 16) png_set_strip_16(png);  // keeps the high byte
  if ((type & PNG_COLOR_MASK_COLOR) == 0) png_set_gray_to_rgb(png);
  if ((type & PNG_COLOR_MASK_ALPHA) == 0 && !trns) png_set_filler(png, 0xff, PNG_FILLER_AFTER);
  png_set_interlace_handling(png);
}

bool readHeader(PngFile& f, Header& h) {
  if (setjmp(png_jmpbuf(f.png))) return false;
  png_read_info(f.png, f.info);
  h.width = png_get_image_width(f.png, f.info);
  h.height = png_get_image_height(f.png, f.info);
  h.storedBits = std::uint64_t{h.width} * h.height * png_get_channels(f.png, f.info) *
                 png_get_bit_depth(f.png, f.info);
  requestRgba8(f.png, f.info);
  png_read_update_info(f.png, f.info);
  h.rowBytes = png_get_rowbytes(f.png, f.info);
  h.channels = png_get_channels(f.png, f.info);
  h.bitDepth = png_get_bit_depth(f.png, f.info);
  return true;
}

bool readPixels(PngFile& f, png_bytepp rows) {
  if (setjmp(png_jmpbuf(f.png))) return false;
  png_read_image(f.png, rows);
  png_read_end(f.png, nullptr);  // the file must be whole (IEND): compare checks written frames
  return true;
}

// Opens a regular file for reading; O_NONBLOCK so that a FIFO cannot hang the open.
std::FILE* openRegular(const std::filesystem::path& path, off_t& size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) throw RenderError(path.string() + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw RenderError(path.string() + ": not a regular file");
  }
  size = st.st_size;
  std::FILE* file = ::fdopen(fd, "rb");
  if (!file) {
    const int err = errno;
    ::close(fd);
    throw RenderError(path.string() + ": cannot open: " + std::strerror(err));
  }
  return file;
}

// Every chunk's length must fit in what is left of the file. libpng allocates a chunk's
// declared length before it reads the data (a zTXt chunk claiming 1.7 GB in a 106-byte file,
// found by the fuzzer, despite png_set_chunk_malloc_max), so a length beyond the file's end is
// refused first: nothing libpng allocates for a chunk can then exceed the file's size. Walks
// the chunk headers from the signature to IEND (or the file's end) and seeks back.
void checkChunkLengths(const std::filesystem::path& path, std::FILE* f, off_t fileSize) {
  off_t pos = 8;  // after the signature
  while (pos + 8 <= fileSize) {
    unsigned char head[8];
    if (::fseeko(f, pos, SEEK_SET) != 0 || std::fread(head, 1, 8, f) != 8) break;
    const std::uint64_t length = (std::uint64_t{head[0]} << 24) | (std::uint64_t{head[1]} << 16) |
                                 (std::uint64_t{head[2]} << 8) | head[3];
    const off_t left = fileSize - pos - 12;  // after the length, type and CRC
    if (length > 0x7fffffffu || static_cast<std::uint64_t>(std::max<off_t>(left, 0)) < length) {
      char type[5] = {};
      for (int i = 0; i < 4; ++i)
        type[i] = head[4 + i] >= 0x20 && head[4 + i] < 0x7f ? static_cast<char>(head[4 + i]) : '?';
      throw RenderError(path.string() + ": truncated or corrupt PNG: the chunk '" + type +
                        "' at byte " + std::to_string(pos) + " claims " + std::to_string(length) +
                        " bytes, the file has " + std::to_string(std::max<off_t>(left, 0)) +
                        " left");
    }
    if (std::memcmp(head + 4, "IEND", 4) == 0) break;
    pos += 12 + static_cast<off_t>(length);
  }
  if (::fseeko(f, 8, SEEK_SET) != 0)
    throw RenderError(path.string() + ": cannot read: " + std::strerror(errno));
}

void checkSize(const std::filesystem::path& path, const Header& h, off_t fileSize) {
  const std::string name = path.string() + ": ";
  if (std::uint64_t{h.width} * h.height > kMaxPngPixels)
    throw RenderError(name + std::to_string(h.width) + "x" + std::to_string(h.height) +
                      " pixels is larger than the limit of " + std::to_string(kMaxPngPixels));
  if (h.storedBits / 8 > kMaxDeflateRatio * static_cast<std::uint64_t>(fileSize))
    throw RenderError(name + "truncated: " + std::to_string(fileSize) + " bytes cannot hold " +
                      std::to_string(h.width) + "x" + std::to_string(h.height) + " pixels");
  if (h.channels != 4 || h.bitDepth != 8 || h.rowBytes != std::size_t{h.width} * 4)
    throw RenderError(name + "unsupported PNG layout");
}

}  // namespace

Image readPng(const std::filesystem::path& path) {
  PngFile f;
  off_t fileSize = 0;
  f.file = openRegular(path, fileSize);
  png_byte sig[8];
  if (std::fread(sig, 1, sizeof sig, f.file) != sizeof sig || png_sig_cmp(sig, 0, sizeof sig) != 0)
    throw RenderError(path.string() + ": not a PNG file");
  checkChunkLengths(path, f.file, fileSize);
  f.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &f, onPngError, onPngWarning);
  f.info = f.png ? png_create_info_struct(f.png) : nullptr;
  if (!f.info) throw RenderError(path.string() + ": out of memory for libpng");
  png_set_read_fn(f.png, &f, onPngRead);
  png_set_sig_bytes(f.png, sizeof sig);
  png_set_user_limits(f.png, kMaxPngSide, kMaxPngSide);  // refused in png_read_info
  png_set_chunk_malloc_max(f.png, kMaxChunkBytes);
  Header h;
  if (!readHeader(f, h))
    throw RenderError(path.string() + ": not a readable PNG (" + f.message +
                      (*f.warning ? std::string("; ") + f.warning : std::string()) + ")");
  checkSize(path, h, fileSize);  // before the pixels are allocated
  Image out;
  out.width = static_cast<int>(h.width);
  out.height = static_cast<int>(h.height);
  out.rgba.resize(h.rowBytes * h.height);
  std::vector<png_bytep> rows(h.height);
  for (png_uint_32 y = 0; y < h.height; ++y) rows[y] = out.rgba.data() + y * h.rowBytes;
  if (!readPixels(f, rows.data()))
    throw RenderError(path.string() + ": truncated or corrupt PNG (" + f.message + ")");
  return out;
}

void writePngTopDown(const std::filesystem::path& path, const Image& image) {
  // writePng takes OpenGL's bottom-first rows: hand it the rows reversed.
  std::vector<std::uint8_t> bottomFirst(image.rgba.size());
  const std::size_t row = static_cast<std::size_t>(image.width) * 4;
  for (int y = 0; y < image.height; ++y)
    std::copy_n(image.rgba.data() + y * row, row,
                bottomFirst.data() + (image.height - 1 - y) * row);
  writePng(path, image.width, image.height, bottomFirst);
}

}  // namespace efgsim::render
