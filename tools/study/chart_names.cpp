#include "tools/study/chart_names.hpp"

#include <fmt/format.h>
#include <cctype>

namespace efgsim {
namespace {

constexpr std::size_t kReadable = 60;  // characters of each text kept (a name stays < 255 bytes)

// Letters, digits, '.' and '-' kept, anything else '_': for reading only, not unique.
std::string readable(const std::string& s) {
  std::string o;
  for (char c : s.substr(0, kReadable)) {
    const bool keep = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-';
    o.push_back(keep ? c : '_');
  }
  return o;
}

}  // namespace

std::string paretoChartName(std::size_t metric, const std::string& metricText) {
  return fmt::format("pareto_{}_{}.png", metric + 1, readable(metricText));
}

std::string convergenceChartName(std::size_t metric, const std::string& metricText,
                                 std::size_t setting, const std::string& settingPath) {
  return fmt::format("convergence_{}_{}_{}_{}.png", metric + 1, setting + 1, readable(metricText),
                     readable(settingPath));
}

}  // namespace efgsim
