#include "render/async_writer.hpp"

namespace efgsim::render {

AsyncWriter::AsyncWriter(std::function<void(const Frame&, long)> write, std::size_t depth)
    : write_(std::move(write)), depth_(depth), worker_([this] { run(); }) {}

AsyncWriter::~AsyncWriter() {
  {
    std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
    queue_.clear();
  }
  cv_.notify_all();
  worker_.join();
}

void AsyncWriter::run() {
  std::unique_lock<std::mutex> lock(m_);
  while (true) {
    cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping
    Frame f = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    const long index = next_++;
    lock.unlock();
    cv_.notify_all();
    try {
      if (!error_) write_(f, index);
    } catch (...) {
      std::lock_guard<std::mutex> g(m_);
      error_ = std::current_exception();
    }
    lock.lock();
    busy_ = false;
    spare_.push_back(std::move(f));
    cv_.notify_all();
  }
}

void AsyncWriter::push(Frame& frame) {
  std::unique_lock<std::mutex> lock(m_);
  cv_.wait(lock, [this] { return queue_.size() < depth_ || error_; });
  if (error_) std::rethrow_exception(error_);
  queue_.push_back(std::move(frame));
  if (!spare_.empty()) {
    frame = std::move(spare_.back());
    spare_.pop_back();
  } else {
    frame = Frame();
  }
  lock.unlock();
  cv_.notify_all();
}

void AsyncWriter::finish() {
  std::unique_lock<std::mutex> lock(m_);
  cv_.wait(lock, [this] { return (queue_.empty() && !busy_) || error_; });
  if (error_) std::rethrow_exception(error_);
}

}  // namespace efgsim::render
