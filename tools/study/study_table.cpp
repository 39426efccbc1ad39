// The tables of `study --collect`: study.csv (every value at full precision) and the table
// at the head of study.md.
#include <fmt/format.h>

#include "tools/study/study_collect.hpp"

namespace efgsim::collect {

std::string g(double x) {
  return std::isfinite(x) ? fmt::format("{:.6g}", x) : "-";
}

std::string csvTable(const StudyData& s) {
  const StudyPlan& plan = s.plan;
  std::string csv = "case";
  for (const auto& v : plan.vary) csv += "," + v.path;
  for (const Metric& m : s.metrics) csv += fmt::format(",{0},{0}:error,{0}:relative_error", m.text);
  csv +=
      ",status,wall_build_s,wall_run_s,wall_s,steps,rhs_evaluations,newton_iterations,unknowns\n";
  for (long k = 0; k < s.n; ++k) {
    const CaseResult& r = s.at(k);
    csv += std::to_string(k);
    for (const auto& v : plan.caseValues(k)) csv += "," + v;
    for (std::size_t m = 0; m < s.metrics.size(); ++m) {
      const bool scalar = s.metrics[m].kind != Metric::Kind::Rms && r.values[m].size() == 1;
      csv += fmt::format(
          ",{},{},{}", scalar ? fmt::format("{:.17g}", r.values[m][0]) : std::string(),
          fmt::format("{:.17g}", s.errorOf(k, m).abs), fmt::format("{:.17g}", s.errorOf(k, m).rel));
    }
    csv +=
        fmt::format(",{},{:.6g},{:.6g},{:.6g},{},{},{},{}\n", r.ok ? "ok" : "failed", r.wallBuild,
                    r.wallRun, s.costOf(k), r.steps, r.rhsEvaluations, r.iterations, r.unknowns);
  }
  return csv;
}

std::string markdownTable(const StudyData& s) {
  const StudyPlan& plan = s.plan;
  const std::size_t M = s.metrics.size();
  std::string md =
      fmt::format("# Study of {}\n\n{} cases; reference: {}.\n\n", plan.scene, s.n, s.refText);
  if (!plan.sets.empty())
    md += fmt::format("Every case: `--set {}`.\n\n", fmt::join(plan.sets, " "));
  md += "| case |";
  for (const auto& v : plan.vary) md += " " + v.path + " |";
  for (const Metric& m : s.metrics)
    md += fmt::format(" {} | rel. error |",
                      m.kind == Metric::Kind::Rms ? m.text + " (abs. error)" : m.text);
  md += " wall [s] | steps | RHS evals | unknowns |\n|---|";
  for (std::size_t i = 0; i < plan.vary.size() + 2 * M + 4; ++i) md += "---|";
  md += "\n";
  for (long k = 0; k < s.n; ++k) {
    const CaseResult& r = s.at(k);
    md += fmt::format("| {}{} |", k, k == s.refCase ? " (ref.)" : "");
    for (const auto& v : plan.caseValues(k)) md += " " + v + " |";
    for (std::size_t m = 0; m < M; ++m) {
      const Error& e = s.errorOf(k, m);
      if (!r.missing[m].empty())
        md += fmt::format(" {} | - |", r.missing[m]);
      else
        md += fmt::format(" {} | {} |",
                          s.metrics[m].kind == Metric::Kind::Rms
                              ? g(e.abs)
                              : fmt::format("{:.10g}", r.values[m][0]),
                          g(e.rel));
    }
    md += fmt::format(" {:.4g} | {} | {} | {} |\n", s.costOf(k), r.steps, r.rhsEvaluations,
                      r.unknowns);
  }
  for (long k = 0; k < s.n; ++k)
    if (!s.at(k).ok) md += fmt::format("\nCase {} failed: {}\n", k, s.at(k).message);
  return md;
}

}  // namespace efgsim::collect
