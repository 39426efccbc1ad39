#include "tools/view/frame_channel.hpp"

#include <cstdio>

namespace efgsim::http {

long FrameChannel::publish(std::shared_ptr<Frame> f) {
  if (!f) return 0;
  std::shared_ptr<const Frame> old;  // the frame replaced, released outside the lock
  long seq = 0;
  {
    std::lock_guard lock(mutex_);
    seq = f->seq = ++seq_;
    old = std::exchange(latest_, std::move(f));
  }
  changed_.notify_all();
  return seq;
}

std::shared_ptr<const Frame> FrameChannel::next(long after,
                                                std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return closed_ || (latest_ && latest_->seq > after); });
  if (closed_ || !latest_ || latest_->seq <= after) return nullptr;
  return latest_;
}

std::shared_ptr<const Frame> FrameChannel::latest() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

void FrameChannel::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

bool FrameChannel::closed() const {
  std::lock_guard lock(mutex_);
  return closed_;
}

void serveMjpeg(const FrameChannel& channel, Stream& out) {
  const std::string type = "multipart/x-mixed-replace; boundary=" + std::string(kMjpegBoundary);
  if (!out.write(streamHead(type))) return;
  long last = 0;
  // The wait is short so that a client that has gone, or stop(), is noticed between frames.
  constexpr std::chrono::milliseconds kPoll(100);
  while (!out.stopping()) {
    const std::shared_ptr<const Frame> f = channel.next(last, kPoll);
    if (!f) {
      if (channel.closed()) return;
      continue;
    }
    last = f->seq;
    char t[64];
    std::snprintf(t, sizeof t, "%.17g", f->t);
    const std::string head =
        "--" + std::string(kMjpegBoundary) +
        "\r\nContent-Type: image/jpeg\r\nContent-Length: " + std::to_string(f->jpeg.size()) +
        "\r\nX-Efgsim-Seq: " + std::to_string(f->seq) + "\r\nX-Efgsim-T: " + t +
        "\r\nX-Efgsim-Step: " + std::to_string(f->step) + "\r\n\r\n";
    if (!out.write(head) || !out.write(f->jpeg) || !out.write("\r\n")) return;
  }
}

}  // namespace efgsim::http
