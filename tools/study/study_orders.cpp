// What `study --collect` reads from the errors: the observed orders of convergence, the
// cheapest case reaching an error level and the Pareto front of error against wall time.
#include <algorithm>
#include <cstdlib>
#include <fmt/format.h>

#include "tools/study/study_collect.hpp"

namespace efgsim::collect {

bool numeric(const std::string& s, double& x) {
  char* end = nullptr;
  x = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(x);
}

// The refinement measure h of a setting: spacing-like settings refine as they fall (dt,
// tolerances, support radius); counts (nodes, cells, Gauss points) as they grow, h = 1/n.
double spacing(const std::string& path, double v) {
  for (const char* count : {"nodes", "cells", "gauss"})
    if (path.size() >= std::string(count).size() &&
        path.compare(path.size() - std::string(count).size(), std::string::npos, count) == 0)
      return 1.0 / v;
  return v;
}

namespace {

// The cases that agree on every setting but variation d, keyed by those settings' text.
std::map<std::string, std::vector<long>> groupsAlong(const StudyData& s, std::size_t d) {
  std::map<std::string, std::vector<long>> groups;
  for (long k = 0; k < s.n; ++k) {
    auto vals = s.plan.caseValues(k);
    std::string others;
    for (std::size_t i = 0; i < vals.size(); ++i)
      if (i != d) others += (others.empty() ? "" : ", ") + s.plan.vary[i].path + " = " + vals[i];
    groups[others].push_back(k);
  }
  return groups;
}

// The series of metric m along variation d over the cases ks, from coarse to fine, its label
// ending in the least-squares fit of log e against log h where there are two points or more.
Series seriesOf(const StudyData& s, std::size_t m, std::size_t d, const std::string& others,
                const std::vector<long>& ks) {
  Series series;
  series.label = others.empty() ? s.plan.vary[d].path : others;
  double x = 0;
  for (long k : ks) {
    const Error& e = s.errorOf(k, m);
    numeric(s.plan.caseValues(k)[d], x);
    // Errors at round-off say nothing about the order.
    if (k != s.refCase && std::isfinite(e.rel) && e.rel > kRoundOff)
      series.points.push_back({spacing(s.plan.vary[d].path, x), e.rel});
  }
  std::sort(series.points.begin(), series.points.end(),
            [](auto& a, auto& b) { return a.first > b.first; });
  if (series.points.size() >= 2) {  // least-squares slope of log e against log h
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double np = static_cast<double>(series.points.size());
    for (const auto& [h, e] : series.points) {
      sx += std::log(h), sy += std::log(e), sxx += std::log(h) * std::log(h),
          sxy += std::log(h) * std::log(e);
    }
    series.label += fmt::format(" (fit p = {:.2f})", (np * sxy - sx * sy) / (np * sxx - sx * sx));
  }
  return series;
}

// The Markdown line of a series: the orders between successive refinements and its fit.
std::string orderLine(const StudyData& s, std::size_t m, std::size_t d, const std::string& others,
                      const Series& series) {
  std::string orders;
  for (std::size_t i = 0; i + 1 < series.points.size(); ++i) {
    const double p = std::log(series.points[i].second / series.points[i + 1].second) /
                     std::log(series.points[i].first / series.points[i + 1].first);
    orders += (orders.empty() ? "" : ", ") + fmt::format("{:.2f}", p);
  }
  const auto fit = series.label.rfind("(fit");
  return fmt::format(
      "\n- {} against {}{}: {}{}", s.metrics[m].text, s.plan.vary[d].path,
      others.empty() ? "" : " (" + others + ")",
      orders.empty() ? "too few points above round-off" : orders,
      fit == std::string::npos ? std::string() : fmt::format(" {}", series.label.substr(fit)));
}

}  // namespace

// Observed order of convergence, per metric and numeric varied setting, within groups of
// cases that agree on every other setting.
Orders convergenceOrders(const StudyData& s) {
  Orders o;
  o.md =
      "\n## Observed order of convergence\n\np = log(e_i / e_i+1) / log(h_i / h_i+1) between "
      "successive refinements, h the setting (1/n for counts), and the least-squares fit of log e "
      "against log h; the reference case and errors at round-off (below 1e-12) are left out.\n";
  for (std::size_t d = 0; d < s.plan.vary.size(); ++d) {
    bool allNumeric = s.plan.vary[d].values.size() >= 2;
    double x = 0;
    for (const auto& v : s.plan.vary[d].values) allNumeric = allNumeric && numeric(v, x);
    if (!allNumeric) continue;
    const auto groups = groupsAlong(s, d);
    for (std::size_t m = 0; m < s.metrics.size(); ++m) {
      for (const auto& [others, ks] : groups) {
        Series series = seriesOf(s, m, d, others, ks);
        o.md += orderLine(s, m, d, others, series);
        o.convergence[{m, d}].push_back(std::move(series));
      }
    }
  }
  o.md += "\n";
  return o;
}

std::vector<std::vector<long>> paretoFronts(const StudyData& s) {
  std::vector<std::vector<long>> fronts(s.metrics.size());
  for (std::size_t m = 0; m < s.metrics.size(); ++m) {
    std::vector<long> ks;
    for (long k = 0; k < s.n; ++k)
      if (k != s.refCase && std::isfinite(s.errorOf(k, m).rel)) ks.push_back(k);
    std::sort(ks.begin(), ks.end(), [&](long a, long b) { return s.costOf(a) < s.costOf(b); });
    double best = INFINITY;
    for (long k : ks)
      if (s.errorOf(k, m).rel < best) {
        best = s.errorOf(k, m).rel;
        fronts[m].push_back(k);
      }
  }
  return fronts;
}

// The cheapest case reaching each error level, and the Pareto front (error against wall time).
std::string cheapestAndFronts(const StudyData& s, const std::vector<std::vector<long>>& fronts) {
  std::string md =
      "\n## Cheapest case reaching an error level (wall time)\n\n| metric | 1 % | 0.1 % | 0.01 % "
      "|\n|---|---|---|---|\n";
  for (std::size_t m = 0; m < s.metrics.size(); ++m) {
    md += "| " + s.metrics[m].text + " |";
    for (double level : {1e-2, 1e-3, 1e-4}) {
      long best = -1;
      for (long k = 0; k < s.n; ++k) {
        const Error& e = s.errorOf(k, m);
        if (k != s.refCase && e.rel <= level && (best < 0 || s.costOf(k) < s.costOf(best)))
          best = k;
      }
      md += best < 0 ? std::string(" none |")
                     : fmt::format(" case {} ({}): {} s, error {} |", best,
                                   fmt::join(s.plan.caseValues(best), ", "), g(s.costOf(best)),
                                   g(s.errorOf(best, m).rel));
    }
    md += "\n";
  }
  for (std::size_t m = 0; m < s.metrics.size(); ++m)
    md +=
        fmt::format("\nPareto front of {} (no case is both cheaper and more accurate): cases {}.\n",
                    s.metrics[m].text, fmt::join(fronts[m], ", "));
  return md;
}

}  // namespace efgsim::collect
