// The latest rendered frame, handed from the session loop to any number of stream clients:
// one slot, never a queue, so a slow reader skips frames and never holds up the publisher.
#pragma once

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>

#include "tools/view/http_server.hpp"

namespace efgsim::http {

struct Frame {
  std::string jpeg;           // the encoded image (JPEG bytes)
  long seq = 0;               // set by FrameChannel::publish: 1, 2, ...
  double t = 0;               // simulated time of the state shown [s]
  long step = 0;              // the simulator's step count at that state
  int width = 0, height = 0;  // [pixels]
};

class FrameChannel {
 public:
  // Never blocks on readers (the lock is held for a pointer swap); sets f->seq = previous + 1
  // and returns it. A null frame is ignored (returns 0).
  long publish(std::shared_ptr<Frame> f);
  // The newest frame with seq > after, waiting at most `timeout`; nullptr on timeout or close().
  std::shared_ptr<const Frame> next(long after, std::chrono::milliseconds timeout) const;
  std::shared_ptr<const Frame> latest() const;
  void close();  // wakes every waiter; next() returns nullptr from then on
  bool closed() const;

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::shared_ptr<const Frame> latest_;
  long seq_ = 0;
  bool closed_ = false;
};

// The multipart boundary of serveMjpeg's stream.
inline constexpr std::string_view kMjpegBoundary = "efgsimframe";

// Serves `channel` as multipart/x-mixed-replace JPEG (each part with Content-Type image/jpeg,
// Content-Length and X-Efgsim-Seq, X-Efgsim-T, X-Efgsim-Step) until the client goes, the
// server stops or the channel is closed; a slow client skips the frames it missed. Starts with
// the latest frame, if any.
void serveMjpeg(const FrameChannel& channel, Stream& out);

}  // namespace efgsim::http
