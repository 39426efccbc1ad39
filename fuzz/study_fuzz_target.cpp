// The fuzz target of what a study parses (tools/study/): --vary and --metric strings and the
// JSON files `study --collect` reads (study.json, case.json). No processes, no runs. The input's
// first line says which: "vary", "metric", "study.json" or "case.json"; the rest is the text.
// --vary and --metric may only throw InputError; the files any std::exception (the caller
// names the file), and a plan that reads and checks has consistent cases.
#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz/fuzz_util.hpp"
#include "tools/common/input_error.hpp"
#include "tools/study/case_run.hpp"
#include "tools/study/metric.hpp"
#include "tools/study/study_plan.hpp"

namespace {

using efgsim::fuzz::check;

// A plan read from study.json: its cases as the collector walks them.
void walkPlan(const efgsim::StudyPlan& plan) {
  plan.check();
  for (const std::string& m : plan.metrics) efgsim::Metric::parse(m);
  const long n = plan.caseCount();
  check(n >= 1);
  for (const long k : {0L, n / 2, n - 1}) {
    const std::vector<std::string> sets = plan.caseSets(k);
    check(sets.size() == plan.sets.size() + plan.vary.size());
    check(plan.caseValues(k).size() == plan.vary.size());
    plan.caseArgs(k, "/tmp/study");
  }
  const efgsim::StudyPlan again = efgsim::StudyPlan::fromJson(plan.toJson());
  check(again.toJson() == plan.toJson());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t nl = input.find('\n');
  if (nl == std::string::npos) return 0;
  const std::string kind = input.substr(0, nl), text = input.substr(nl + 1);
  if (kind == "vary" || kind == "metric") {
    try {
      if (kind == "vary") {
        const efgsim::Variation v = efgsim::StudyPlan::parseVary(text);
        check(!v.path.empty() && !v.values.empty());
      } else {
        efgsim::Metric::parse(text);
      }
    } catch (const efgsim::InputError& e) {
      check(*e.what() != '\0');
    }
  } else if (kind == "study.json" || kind == "case.json") {
    try {
      const nlohmann::json j = nlohmann::json::parse(text);
      if (kind == "study.json")
        walkPlan(efgsim::StudyPlan::fromJson(j));
      else
        efgsim::toJson(efgsim::caseFromJson(j));
    } catch (const std::exception& e) {
      check(*e.what() != '\0');
    }
  }
  return 0;
}
