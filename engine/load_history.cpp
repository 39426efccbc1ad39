#include "engine/load_history.hpp"

#include <algorithm>

namespace efgsim {

double LoadHistory::factor(double time, int side) const {
  switch (kind) {
    case Kind::Constant:
      return 1.0;
    case Kind::Pulse:
      if (time == start) return side < 0 ? 0.0 : 1.0;
      if (time == end) return side > 0 ? 0.0 : 1.0;
      return (time > start && time < end) ? 1.0 : 0.0;
    case Kind::Table: {
      if (t.empty()) return 0.0;
      if (time <= t.front()) return f.front();
      if (time >= t.back()) return f.back();
      const auto it = std::upper_bound(t.begin(), t.end(), time);
      const auto k = static_cast<std::size_t>(it - t.begin());
      const double s = (time - t[k - 1]) / (t[k] - t[k - 1]);
      return f[k - 1] + s * (f[k] - f[k - 1]);
    }
  }
  return 0.0;
}

std::vector<double> LoadHistory::breakpoints() const {
  switch (kind) {
    case Kind::Constant:
      return {};
    case Kind::Pulse:
      return {start, end};
    case Kind::Table:
      return t;
  }
  return {};
}

}  // namespace efgsim
