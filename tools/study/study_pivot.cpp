#include "tools/study/study_pivot.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <string_view>

#include "tools/common/input_error.hpp"
#include "tools/study/study_collect.hpp"

namespace efgsim {
namespace {
using collect::StudyData;

// The varied setting that name stands for: its path, or the one path that ends in ".name".
std::size_t settingOf(const std::string& name, const std::string& where, const StudyPlan& plan) {
  std::vector<std::size_t> hits;
  std::string paths;
  for (std::size_t i = 0; i < plan.vary.size(); ++i) {
    const std::string& path = plan.vary[i].path;
    if (path == name) return i;
    if (path.size() > name.size() &&
        path.compare(path.size() - name.size(), name.size(), name) == 0 &&
        path[path.size() - name.size() - 1] == '.')
      hits.push_back(i);
    paths.append(paths.empty() ? "" : ", ").append(path);
  }
  if (hits.size() == 1) return hits[0];
  if (hits.empty())
    throw InputError(where, name,
                     fmt::format("is not a varied setting (the --vary settings are {})", paths));
  std::string both;
  for (std::size_t i : hits) both.append(both.empty() ? "" : ", ").append(plan.vary[i].path);
  throw InputError(
      where, name,
      fmt::format("matches {} varied settings ({}): give more of the path", hits.size(), both));
}

Pivot::Cells cellsOf(const std::string& cells) {
  if (cells.empty() || cells == "value") return Pivot::Cells::Value;
  if (cells == "ratio") return Pivot::Cells::Ratio;
  if (cells == "relative_error") return Pivot::Cells::RelativeError;
  throw InputError("--pivot-cells " + cells, "", "expected value, ratio or relative_error");
}

// A table cell showing text as it is: no control bytes, no '|' that would end the cell.
std::string cell(std::string_view text) {
  std::string out;
  for (const char c : printable(text)) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

// The cases of one table: the other settings' values (label) and case [row * columns + column].
struct Group {
  std::string label;
  std::vector<long> cases;
};

std::vector<Group> groupsOf(const StudyPlan& plan, const Pivot& p) {
  const std::size_t columns = plan.vary[p.column].values.size();
  const std::size_t cells = plan.vary[p.row].values.size() * columns;
  std::vector<Group> groups;
  std::map<std::string, std::size_t> index;
  for (long k = 0; k < plan.caseCount(); ++k) {
    std::vector<std::size_t> at(plan.vary.size());  // the value index of each setting
    for (std::size_t i = plan.vary.size(), rest = static_cast<std::size_t>(k); i-- > 0;) {
      at[i] = rest % plan.vary[i].values.size();
      rest /= plan.vary[i].values.size();
    }
    std::string label;
    for (std::size_t i = 0; i < plan.vary.size(); ++i)
      if (i != p.row && i != p.column)
        label.append(label.empty() ? "" : ", ")
            .append(plan.vary[i].path + " = " + plan.vary[i].values[at[i]]);
    const auto [it, fresh] = index.emplace(label, groups.size());
    if (fresh) groups.push_back({label, std::vector<long>(cells, -1)});
    groups[it->second].cases[at[p.row] * columns + at[p.column]] = k;
  }
  return groups;
}

// The reference value that case k's metric m is compared with (NaN where there is none).
double referenceOf(const StudyData& s, long k, std::size_t m) {
  if (s.closed) return s.closedRef.values[static_cast<std::size_t>(k)][m];
  return s.ref[m].size() == 1 ? s.ref[m][0] : NAN;
}

std::string cellOf(const StudyData& s, const Pivot& p, long k, std::size_t m) {
  const CaseResult& r = s.at(k);
  if (!r.missing[m].empty()) return "-";
  const bool rms = s.metrics[m].kind == Metric::Kind::Rms;
  switch (p.cells) {
    case Pivot::Cells::Ratio:
      return collect::g(r.values[m][0] / referenceOf(s, k, m));
    case Pivot::Cells::RelativeError:
      return collect::g(s.errorOf(k, m).rel);
    case Pivot::Cells::Value:
      break;
  }
  return rms ? collect::g(s.errorOf(k, m).abs) : fmt::format("{:.10g}", r.values[m][0]);
}

std::string caption(const StudyData& s, const Pivot& p, std::size_t m) {
  const std::string& text = s.metrics[m].text;
  switch (p.cells) {
    case Pivot::Cells::Ratio:
      return text + " / reference";
    case Pivot::Cells::RelativeError:
      return "relative error of " + text;
    case Pivot::Cells::Value:
      break;
  }
  return s.metrics[m].kind == Metric::Kind::Rms ? text + " (abs. error)" : text;
}

std::string table(const StudyData& s, const Pivot& p, std::size_t m, const Group& group) {
  const Variation &rows = s.plan.vary[p.row], &columns = s.plan.vary[p.column];
  std::string md = fmt::format("| {} \\ {} |", cell(p.rowName), cell(p.columnName));
  for (const auto& v : columns.values) md += fmt::format(" {} |", cell(v));
  md += "\n|---|";
  for (std::size_t j = 0; j < columns.values.size(); ++j) md += "---:|";
  std::string notes;
  for (std::size_t i = 0; i < rows.values.size(); ++i) {
    md += fmt::format("\n| {} |", cell(rows.values[i]));
    for (std::size_t j = 0; j < columns.values.size(); ++j) {
      const long k = group.cases[i * columns.values.size() + j];
      md += fmt::format(" {} |", cellOf(s, p, k, m));
      if (!s.at(k).missing[m].empty())
        notes += fmt::format("\nCase {} ({}): {}\n", k,
                             cell(fmt::format("{}", fmt::join(s.plan.caseValues(k), ", "))),
                             cell(s.at(k).ok ? s.at(k).missing[m] : s.at(k).message));
    }
  }
  return fmt::format("{}\n{}", md, notes);
}

}  // namespace

Pivot parsePivot(const std::string& pivot, const std::string& cells, const StudyPlan& plan,
                 const std::vector<Metric>& metrics) {
  Pivot p;
  p.text = pivot;
  p.cellsText = cells;
  if (pivot.empty()) {
    if (!cells.empty()) throw InputError("--pivot-cells " + cells, "", "needs --pivot ROW,COLUMN");
    return p;
  }
  const std::string where = "--pivot " + pivot;
  const auto comma = pivot.find(',');
  if (comma == std::string::npos || comma == 0 || comma + 1 == pivot.size() ||
      pivot.find(',', comma + 1) != std::string::npos)
    throw InputError(where, "",
                     "expected ROW,COLUMN, two varied settings, e.g. --pivot support,boundary");
  p.rowName = pivot.substr(0, comma);
  p.columnName = pivot.substr(comma + 1);
  p.row = settingOf(p.rowName, where, plan);
  p.column = settingOf(p.columnName, where, plan);
  if (p.row == p.column)
    throw InputError(where, plan.vary[p.row].path,
                     "rows and columns are the same setting: give two varied settings");
  p.cells = cellsOf(cells);
  if (p.cells == Pivot::Cells::Ratio)
    for (const Metric& m : metrics)
      if (m.kind == Metric::Kind::Rms)
        throw InputError(
            "--pivot-cells " + cells, m.text,
            "an rms: metric has no single value to divide by the reference's: use relative_error");
  p.enabled = true;
  return p;
}

std::string pivotArguments(const Pivot& p) {
  if (!p.enabled) return "";
  return " --pivot " + p.text + (p.cellsText.empty() ? "" : " --pivot-cells " + p.cellsText);
}

std::string pivotTables(const StudyData& s, const Pivot& p) {
  const StudyPlan& plan = s.plan;
  std::string md = fmt::format("# Pivot of the study of {}\n\n{} cases; reference: {}.\n\n",
                               printable(plan.scene), s.n, printable(s.refText));
  if (!plan.sets.empty())
    md += fmt::format("Every case: `--set {}`.\n\n",
                      printable(fmt::format("{}", fmt::join(plan.sets, " "))));
  md += fmt::format("Rows: {}; columns: {}.\n", printable(plan.vary[p.row].path),
                    printable(plan.vary[p.column].path));
  const std::vector<Group> groups = groupsOf(plan, p);
  for (std::size_t m = 0; m < s.metrics.size(); ++m) {
    md += fmt::format("\n## {}\n", printable(caption(s, p, m)));
    for (const Group& group : groups) {
      if (!group.label.empty()) md += fmt::format("\n### {}\n", printable(group.label));
      md += fmt::format("\n{}", table(s, p, m, group));
    }
  }
  return md;
}

}  // namespace efgsim
