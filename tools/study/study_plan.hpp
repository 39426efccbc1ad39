#pragma once
// A study's design: the scene, the overrides for every case, the variations (their cross
// product are the cases, the last --vary changing fastest), the metrics and the reference. It
// is written to DIR/study.json, so that `study --collect DIR` can merge case results that ran
// anywhere (another process, another machine).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace efgsim {

struct Variation {
  std::string path;                 // a --set path
  std::vector<std::string> values;  // from coarse to fine
};

// The most cases a study may have (StudyPlan::check).
inline constexpr long kMaxStudyCases = 100000;

struct StudyPlan {
  std::string scene;              // absolute path
  std::vector<std::string> sets;  // PATH=VALUE for every case
  std::vector<Variation> vary;
  std::vector<std::string> metrics;
  std::string reference = "auto";  // auto | finest | case:K | FILE (a case.json)

  // "--vary PATH=V1,V2" -> a Variation; throws InputError naming the --vary: no '=', an
  // empty or spaced path, no values, an empty value, a value given twice (also as a number).
  static Variation parseVary(const std::string& text);
  // Each setting varied by one --vary, each value once, each metric once (the tables and file
  // names tell them apart by these), at most kMaxStudyCases cases; throws InputError naming the
  // arguments.
  void check() const;
  long caseCount() const;
  // The overrides of case k (0-based): sets, then one PATH=VALUE per variation.
  std::vector<std::string> caseSets(long k) const;
  // The variation values of case k, one per --vary.
  std::vector<std::string> caseValues(long k) const;
  // A self-contained command that runs case k into dir (absolute paths, shell-quoted).
  std::string caseCommand(long k, const std::string& exe, const std::string& dir) const;
  std::vector<std::string> caseArgs(long k, const std::string& dir) const;  // without the exe

  nlohmann::json toJson() const;
  static StudyPlan fromJson(const nlohmann::json& j);  // throws std::runtime_error
};

// DIR/cases/case_0007 for case 7.
std::string caseDir(const std::string& dir, long k);

}  // namespace efgsim
