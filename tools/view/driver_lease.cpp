#include "tools/view/driver_lease.hpp"

namespace efgsim {

bool DriverLease::claim(const std::string& client) {
  std::lock_guard lock(m_);
  const auto now = std::chrono::steady_clock::now();
  if (held_ && driver_ != client && now - last_ < idle_) return false;
  driver_ = client;
  held_ = true;
  last_ = now;
  return true;
}

bool DriverLease::holds(const std::string& client) const {
  std::lock_guard lock(m_);
  return held_ && driver_ == client && std::chrono::steady_clock::now() - last_ < idle_;
}

}  // namespace efgsim
