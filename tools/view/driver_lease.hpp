#pragma once
// One client drives efgsim view at a time (commands, panel input); the others watch. A client
// names itself with a random id (the page makes one); the driver keeps the lease while it uses
// it, and it passes to whoever asks once the driver has been quiet for `idle`.
#include <chrono>
#include <mutex>
#include <string>

namespace efgsim {

class DriverLease {
 public:
  explicit DriverLease(std::chrono::milliseconds idle = std::chrono::seconds(10)) : idle_(idle) {}
  // True if `client` drives now (taking a free or lapsed lease).
  bool claim(const std::string& client);
  // True if `client` holds the lease (without taking it).
  bool holds(const std::string& client) const;

 private:
  mutable std::mutex m_;
  std::chrono::milliseconds idle_;
  std::string driver_;
  bool held_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace efgsim
