#include "tools/view/jpeg_encoder.hpp"

#include <stdexcept>
#include <turbojpeg.h>

namespace efgsim {

JpegEncoder::JpegEncoder(int width, int height, int quality)
    : w_(width), h_(height), quality_(quality) {
  handle_ = tjInitCompress();
  if (!handle_) throw std::runtime_error("libturbojpeg: tjInitCompress failed");
  capacity_ = tjBufSize(w_, h_, TJSAMP_420);
  buffer_ = tjAlloc(static_cast<int>(capacity_));
  if (!buffer_) {
    tjDestroy(handle_);
    throw std::runtime_error("libturbojpeg: no memory for a frame");
  }
}

JpegEncoder::~JpegEncoder() {
  tjFree(buffer_);
  tjDestroy(handle_);
}

std::string JpegEncoder::encode(const std::vector<std::uint8_t>& rgba) {
  if (rgba.size() != static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_) * 4)
    throw std::runtime_error("JpegEncoder: the frame has the wrong size");
  unsigned long size = capacity_;
  // TJFLAG_NOREALLOC: the buffer of tjBufSize always suffices; BOTTOMUP: OpenGL's row order.
  if (tjCompress2(handle_, rgba.data(), w_, 0, h_, TJPF_RGBA, &buffer_, &size, TJSAMP_420, quality_,
                  TJFLAG_NOREALLOC | TJFLAG_BOTTOMUP | TJFLAG_FASTDCT) != 0)
    throw std::runtime_error(std::string("libturbojpeg: ") + tjGetErrorStr2(handle_));
  return std::string(reinterpret_cast<const char*>(buffer_), size);
}

}  // namespace efgsim
