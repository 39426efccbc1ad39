#include "tools/study/study_plan.hpp"

#include <fmt/format.h>

#include <cstdlib>

#include "tools/common/input_error.hpp"

namespace efgsim {
namespace {

std::string quote(const std::string& s) {
  if (!s.empty() &&
      s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                          "_-+=.,/:@%") == std::string::npos)
    return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s.append(s.empty() ? "" : sep).append(x);
  return s;
}

bool number(const std::string& s, double& x) {
  char* end = nullptr;
  x = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

// A value given twice would be two cases of the same setting, and two equal refinements make
// an order of convergence 0/0: every value of a variation is distinct, as text and as number.
void checkValues(const Variation& v, const std::string& where) {
  if (v.values.empty()) throw InputError(where, v.path, "no values");
  for (std::size_t i = 0; i < v.values.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      double a = 0, b = 0;
      if (v.values[i] == v.values[j] ||
          (number(v.values[i], a) && number(v.values[j], b) && a == b))
        throw InputError(
            where, v.path,
            fmt::format("values {} ({}) and {} ({}) are the same: give each value once", j + 1,
                        v.values[j], i + 1, v.values[i]));
    }
}

}  // namespace

std::string caseDir(const std::string& dir, long k) {
  return fmt::format("{}/cases/case_{:04d}", dir, k);
}

Variation StudyPlan::parseVary(const std::string& text) {
  const std::string where = "--vary " + text;
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(where, "", "expected PATH=V1,V2,..., e.g. solver.dt=2e-3,1e-3,5e-4");
  Variation v;
  v.path = text.substr(0, eq);
  if (v.path.find_first_of(" \t\n\r") != std::string::npos || v.path.front() == '.' ||
      v.path.back() == '.' || v.path.find("..") != std::string::npos)
    throw InputError(where, v.path, "a key path is dotted keys without spaces, e.g. solver.dt");
  if (eq + 1 == text.size()) throw InputError(where, v.path, "no values after '=': give V1,V2,...");
  const std::string rest = text.substr(eq + 1);
  std::size_t start = 0;
  while (true) {
    const auto comma = rest.find(',', start);
    const std::string item =
        rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty())
      throw InputError(where, v.path,
                       fmt::format("value {} of the list is empty", v.values.size() + 1));
    if (v.values.size() == 10000) throw InputError(where, v.path, "more than 10000 values");
    v.values.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  checkValues(v, where);
  return v;
}

void StudyPlan::check() const {
  for (std::size_t i = 0; i < vary.size(); ++i) {
    const std::string where = fmt::format("--vary {}={}", vary[i].path, join(vary[i].values, ","));
    checkValues(vary[i], where);
    for (std::size_t j = 0; j < i; ++j)
      if (vary[j].path == vary[i].path)
        throw InputError(where, vary[i].path,
                         fmt::format("also varied by --vary {}={}: vary each setting once, "
                                     "with all its values",
                                     vary[j].path, join(vary[j].values, ",")));
  }
  for (std::size_t i = 0; i < metrics.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (metrics[i] == metrics[j]) throw InputError("--metric " + metrics[i], "", "given twice");
  // The count of cases, bounded as it is multiplied: five lists of 10000 values overflowed a
  // long in caseCount() (undefined behaviour; a wrapped count passed the limit).
  long n = 1;
  for (const auto& v : vary) {
    n *= static_cast<long>(v.values.size());
    if (n > kMaxStudyCases)
      throw InputError("study", "",
                       fmt::format("more than {} cases (the product of the --vary lists' lengths)",
                                   kMaxStudyCases));
  }
}

long StudyPlan::caseCount() const {
  long n = 1;
  for (const auto& v : vary) n *= static_cast<long>(v.values.size());
  return n;
}

std::vector<std::string> StudyPlan::caseValues(long k) const {
  std::vector<std::string> out(vary.size());
  for (std::size_t i = vary.size(); i-- > 0;) {
    const long n = static_cast<long>(vary[i].values.size());
    out[i] = vary[i].values[static_cast<std::size_t>(k % n)];
    k /= n;
  }
  return out;
}

std::vector<std::string> StudyPlan::caseSets(long k) const {
  std::vector<std::string> s = sets;
  const auto values = caseValues(k);
  for (std::size_t i = 0; i < vary.size(); ++i) s.push_back(vary[i].path + "=" + values[i]);
  return s;
}

std::vector<std::string> StudyPlan::caseArgs(long k, const std::string& dir) const {
  std::vector<std::string> a{"study", scene};
  for (const auto& v : vary) a.insert(a.end(), {"--vary", v.path + "=" + join(v.values, ",")});
  for (const auto& m : metrics) a.insert(a.end(), {"--metric", m});
  for (const auto& s : sets) a.insert(a.end(), {"--set", s});
  a.insert(a.end(), {"--only", std::to_string(k), "-o", dir});
  return a;
}

std::string StudyPlan::caseCommand(long k, const std::string& exe, const std::string& dir) const {
  std::string c = quote(exe);
  for (const auto& a : caseArgs(k, dir)) c.append(" ").append(quote(a));
  return c;
}

nlohmann::json StudyPlan::toJson() const {
  nlohmann::json j;
  j["format"] = "efgsim-study";
  j["version"] = 1;
  j["scene"] = scene;
  j["sets"] = sets;
  j["vary"] = nlohmann::json::array();
  for (const auto& v : vary) j["vary"].push_back({{"path", v.path}, {"values", v.values}});
  j["metrics"] = metrics;
  j["reference"] = reference;
  j["cases"] = caseCount();
  return j;
}

StudyPlan StudyPlan::fromJson(const nlohmann::json& j) {
  if (j.value("format", "") != "efgsim-study") throw std::runtime_error("not an efgsim study plan");
  StudyPlan p;
  p.scene = j.at("scene").get<std::string>();
  p.sets = j.at("sets").get<std::vector<std::string>>();
  for (const auto& v : j.at("vary"))
    p.vary.push_back(
        {v.at("path").get<std::string>(), v.at("values").get<std::vector<std::string>>()});
  p.metrics = j.at("metrics").get<std::vector<std::string>>();
  p.reference = j.at("reference").get<std::string>();
  p.check();
  return p;
}

}  // namespace efgsim
