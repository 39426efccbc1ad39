#pragma once
// Frames are encoded on a worker thread while the next one is drawn: a bounded queue between
// the drawing thread and a writer (PNG files or the ffmpeg pipe). An error in the writer is
// rethrown on the drawing thread at the next push or at finish().
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace efgsim::render {

class AsyncWriter {
 public:
  using Frame = std::vector<std::uint8_t>;
  AsyncWriter(std::function<void(const Frame&, long index)> write, std::size_t depth = 3);
  ~AsyncWriter();  // stops the worker; frames still queued are dropped
  AsyncWriter(const AsyncWriter&) = delete;
  AsyncWriter& operator=(const AsyncWriter&) = delete;

  // Queues a frame (blocks while the queue is full); `frame` is swapped with a recycled buffer.
  void push(Frame& frame);
  // Waits until every queued frame is written; rethrows a writer error.
  void finish();

 private:
  void run();
  std::function<void(const Frame&, long)> write_;
  std::size_t depth_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Frame> queue_;
  std::vector<Frame> spare_;
  long next_ = 0;
  bool stop_ = false, busy_ = false;
  std::exception_ptr error_;
  std::thread worker_;
};

}  // namespace efgsim::render
