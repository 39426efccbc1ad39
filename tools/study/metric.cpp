#include "tools/study/metric.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "tools/common/input_error.hpp"

namespace efgsim {
namespace {

[[noreturn]] void bad(const std::string& text, const std::string& why) {
  throw InputError("--metric " + text, "", why);
}

}  // namespace

Metric Metric::parse(const std::string& text) {
  Metric m;
  m.text = text;
  if (text.empty()) bad(text, "empty metric");
  if (text.rfind("rms:", 0) == 0) {
    m.kind = Kind::Rms;
    m.column = text.substr(4);
    if (m.column.empty()) bad(text, "rms: needs a column, e.g. rms:spaghetti.end.x");
    return m;
  }
  if (text.rfind("contact", 0) == 0 && text.find('.') == std::string::npos) {
    const std::string n = text.substr(7);
    char* end = nullptr;
    const long k = std::strtol(n.c_str(), &end, 10);
    if (n.empty() || end != n.c_str() + n.size() || k < 1 || k > 100000)
      bad(text, "expected contactN with N >= 1, e.g. contact1");
    m.kind = Kind::Contact;
    m.contact = static_cast<int>(k);
    return m;
  }
  const auto at = text.rfind('@');
  if (at == std::string::npos) {
    m.kind = Kind::Static;
    m.column = text;
    return m;
  }
  m.column = text.substr(0, at);
  const std::string t = text.substr(at + 1);
  char* end = nullptr;
  errno = 0;
  m.t = std::strtod(t.c_str(), &end);
  if (m.column.empty() || t.empty() || end != t.c_str() + t.size() || errno == ERANGE ||
      !std::isfinite(m.t) || m.t < 0.0)
    bad(text, "expected COLUMN@T with a time T >= 0, e.g. spaghetti.end.x@2.5");
  return m;
}

std::vector<std::string> staticColumns(const std::vector<std::string>& beamNames) {
  std::vector<std::string> c;
  for (const auto& b : beamNames)
    for (const char* end : {"start", "end"})
      for (const char* q : {"u", "v", "phi"}) c.push_back(b + "." + end + "." + q);
  return c;
}

}  // namespace efgsim
