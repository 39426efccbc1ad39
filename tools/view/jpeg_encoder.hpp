#pragma once
// JPEG frames for efgsim view's live stream (libturbojpeg): RGBA read back from OpenGL, bottom
// row first, to a baseline JPEG (4:2:0, fast DCT). The output buffer is allocated once for the
// frame size and reused.
#include <cstdint>
#include <string>
#include <vector>

namespace efgsim {

class JpegEncoder {
 public:
  JpegEncoder(int width, int height, int quality = 80);  // throws std::runtime_error
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;
  // Compresses w * h * 4 bytes of RGBA, bottom row first; throws std::runtime_error.
  std::string encode(const std::vector<std::uint8_t>& rgba);

 private:
  void* handle_ = nullptr;  // tjhandle
  int w_, h_, quality_;
  unsigned char* buffer_ = nullptr;  // tjAlloc'd, tjBufSize(w, h, 4:2:0) bytes
  unsigned long capacity_ = 0;
};

}  // namespace efgsim
