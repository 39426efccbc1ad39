#include "tools/study/study_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "render/image_output.hpp"
#include "tools/common/input_error.hpp"
#include "tools/common/output_files.hpp"
#include "tools/scene/scene_loader.hpp"
#include "tools/study/case_run.hpp"
#include "tools/study/closed_form.hpp"
#include "tools/study/study_collect.hpp"
#include "tools/study/study_pivot.hpp"
#include "tools/study/study_plan.hpp"
#include "tools/common/messages.hpp"

namespace efgsim {
namespace fs = std::filesystem;
namespace {
using namespace collect;

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw InputError(p.string(), "", "cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(p.string(), "", std::string("not readable JSON: ") + e.what());
  }
}

CaseResult readCase(const fs::path& file) {
  try {
    return caseFromJson(readJson(file));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(file.string(), "", std::string("not a case result: ") + e.what());
  }
}

// A case.json in DIR/cases/case_K must be case K's result for this plan: its case number,
// overrides and metrics are the plan's (a file copied from another case or study is refused).
CaseResult readPlanCase(const fs::path& file, const StudyPlan& plan, long k) {
  const nlohmann::json j = readJson(file);
  const auto field = [&](const char* name) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(name))
      throw InputError(file.string(), name,
                       "missing: the file is not a case result of efgsim study --only");
    return j[name];
  };
  if (field("case") != nlohmann::json(k))
    throw InputError(
        file.string(), "case",
        fmt::format("is {}: this is not the result of case {}", field("case").dump(), k));
  if (field("sets") != nlohmann::json(plan.caseSets(k)))
    throw InputError(file.string(), "sets",
                     fmt::format("are {}, but case {} of {} has {}", field("sets").dump(), k,
                                 plan.scene, nlohmann::json(plan.caseSets(k)).dump()));
  if (field("metrics") != nlohmann::json(plan.metrics))
    throw InputError(file.string(), "metrics",
                     fmt::format("are {}, but the study measures {}", field("metrics").dump(),
                                 nlohmann::json(plan.metrics).dump()));
  try {
    return caseFromJson(j);
  } catch (const std::exception& e) {
    throw InputError(file.string(), "", std::string("not a case result: ") + e.what());
  }
}

Error error(const Metric& m, const std::vector<double>& v, const std::vector<double>& ref) {
  Error e;
  if (v.size() != ref.size() || v.empty()) return e;
  if (m.kind == Metric::Kind::Rms) {
    double d2 = 0.0, r2 = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      d2 += (v[i] - ref[i]) * (v[i] - ref[i]);
      r2 += ref[i] * ref[i];
    }
    e.abs = std::sqrt(d2 / static_cast<double>(v.size()));
    e.rel = r2 > 0.0 ? e.abs / std::sqrt(r2 / static_cast<double>(v.size())) : e.abs;
  } else {
    e.abs = std::abs(v[0] - ref[0]);
    e.rel = ref[0] != 0.0 ? e.abs / std::abs(ref[0]) : e.abs;
  }
  return e;
}

StudyPlan readPlan(const fs::path& dir) {
  try {
    return StudyPlan::fromJson(readJson(dir / "study.json"));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError((dir / "study.json").string(), "",
                     std::string("not a study plan: ") + e.what());
  }
}

// Reads every case's result into s.cases; returns the cases that have none yet.
std::vector<long> loadCases(StudyData& s) {
  s.cases.assign(static_cast<std::size_t>(s.n), CaseResult{});
  std::vector<long> missing;
  for (long k = 0; k < s.n; ++k) {
    const fs::path f = fs::path(caseDir(s.dir.string(), k)) / "case.json";
    if (!fs::exists(f)) {
      missing.push_back(k);
      continue;
    }
    CaseResult& c = s.cases[static_cast<std::size_t>(k)] = readPlanCase(f, s.plan, k);
    for (std::size_t m = 0; m < s.metrics.size(); ++m) {
      const std::size_t want = s.metrics[m].kind == Metric::Kind::Rms ? kRmsIntervals + 1 : 1;
      if (c.missing[m].empty() && c.values[m].size() != want)
        throw InputError(f.string(), "",
                         fmt::format("metric {} has {} values, not {}", s.metrics[m].text,
                                     c.values[m].size(), want));
    }
  }
  return missing;
}

// The reference is a case: the finest (last) one, or case:K.
void referenceCase(StudyData& s) {
  const std::string& refSpec = s.refSpec;
  const long n = s.n;
  s.refCase = n - 1;
  if (refSpec.rfind("case:", 0) == 0) {
    double x = 0;
    if (!numeric(refSpec.substr(5), x) || x < 0 || x >= static_cast<double>(n) ||
        x != std::floor(x))
      throw InputError("--reference " + refSpec, "",
                       fmt::format("expected case:K with K in 0..{}", n - 1));
    s.refCase = static_cast<long>(x);
  }
  const CaseResult& r = s.at(s.refCase);
  if (!r.ok)
    throw InputError("--reference " + refSpec, "",
                     fmt::format("the reference case {} failed: {}", s.refCase, r.message));
  s.ref = r.values;
  s.refText =
      fmt::format("case {} ({}){}", s.refCase, fmt::join(s.plan.caseValues(s.refCase), ", "),
                  s.refCase == n - 1 ? ", the finest: the last case of the cross product" : "");
  if (refSpec == "auto" && s.closedRef.inScene)
    s.refText += fmt::format(" (the scene's closed form does not apply: {})", s.closedRef.why);
}

// The reference is another run: a case.json or the directory holding one.
fs::path referenceFile(const std::string& refSpec) {
  fs::path f = refSpec;
  if (fs::is_directory(f)) f /= "case.json";
  return f;
}

void referenceRun(StudyData& s) {
  const fs::path f = referenceFile(s.refSpec);
  // Matched by metric name; an rms metric also needs the same sample times (t_end).
  const CaseResult r = readCase(f);
  if (!r.ok) throw InputError(f.string(), "", "the reference run failed: " + r.message);
  for (std::size_t m = 0; m < s.metrics.size(); ++m) {
    const auto it = std::find(r.metrics.begin(), r.metrics.end(), s.metrics[m].text);
    if (it == r.metrics.end())
      throw InputError(f.string(), "",
                       "the reference run did not measure " + s.metrics[m].text + " (it measured " +
                           fmt::format("{}", fmt::join(r.metrics, ", ")) + ")");
    const std::size_t i = static_cast<std::size_t>(it - r.metrics.begin());
    if (!r.missing[i].empty())
      throw InputError(f.string(), "", s.metrics[m].text + ": " + r.missing[i]);
    s.ref[m] = r.values[i];
  }
  s.refText = "the run in " + f.string();
}

// The reference: a closed form in the scene, the finest (last) case, a given case or file.
void chooseReference(StudyData& s, const std::string& refSpec) {
  s.refSpec = refSpec;
  s.ref.assign(s.metrics.size(), {});
  s.closed = refSpec == "closed";
  if (refSpec == "auto" || s.closed) {
    s.closedRef = closedReference(s.plan, s.metrics);
    if (s.closed && !s.closedRef.applies()) throw closedRefused(s.closedRef);
    s.closed = s.closedRef.applies();
  }
  if (s.closed)
    s.refText = "the scene's closed form, " + s.closedRef.source;
  else if (refSpec == "auto" || refSpec == "finest" || refSpec.rfind("case:", 0) == 0)
    referenceCase(s);
  else
    referenceRun(s);
}

// An rms metric compares samples at the same times: every case must share the t_end.
void checkSampleTimes(const StudyData& s) {
  for (std::size_t m = 0; m < s.metrics.size(); ++m) {
    if (s.metrics[m].kind != Metric::Kind::Rms) continue;
    const double t0 = s.cases[0].tEnd;
    for (long k = 0; k < s.n; ++k)
      if (s.at(k).tEnd != t0)
        throw InputError(s.plan.scene, "solver.t_end",
                         fmt::format("{}: cases end at different times ({} and {})",
                                     s.metrics[m].text, t0, s.at(k).tEnd));
    if (!s.closed && s.refCase < 0) {
      const fs::path f = referenceFile(s.refSpec);
      if (readCase(f).tEnd != t0)
        throw InputError(f.string(), "solver.t_end",
                         fmt::format("{}: the reference run ends at {}, the cases at {}",
                                     s.metrics[m].text, readCase(f).tEnd, t0));
    }
  }
}

// Errors and costs.
void computeErrors(StudyData& s) {
  const std::size_t M = s.metrics.size();
  s.err.assign(static_cast<std::size_t>(s.n), std::vector<Error>(M));
  s.cost.assign(static_cast<std::size_t>(s.n), 0.0);
  for (long k = 0; k < s.n; ++k) {
    const CaseResult& r = s.at(k);
    s.cost[static_cast<std::size_t>(k)] = r.wallBuild + r.wallRun;
    for (std::size_t m = 0; m < M; ++m)
      if (r.missing[m].empty())
        s.err[static_cast<std::size_t>(k)][m] =
            error(s.metrics[m], r.values[m],
                  s.closed ? std::vector<double>{s.closedRef.values[static_cast<std::size_t>(k)][m]}
                           : s.ref[m]);
  }
}

}  // namespace

std::string findGnuplot() {
  return render::findOnPath("gnuplot");
}

int collectStudy(const CollectOptions& o) {
  StudyData s;
  s.dir = o.dir;
  s.plan = readPlan(s.dir);
  if (o.plots && findGnuplot().empty())
    throw OutputError("gnuplot is not on PATH (apt-get install gnuplot-nox), or use --no-plots");
  for (const auto& m : s.plan.metrics) s.metrics.push_back(Metric::parse(m));
  const Pivot pivot = parsePivot(o.pivot, o.pivotCells, s.plan, s.metrics);
  s.n = s.plan.caseCount();
  const std::vector<long> missing = loadCases(s);
  if (!missing.empty()) {
    std::string list;
    for (long k : missing) list += (list.empty() ? "" : ", ") + std::to_string(k);
    printError("efgsim study: {}: {} of {} cases have no result yet (case {}); run them first\n",
               s.dir.string(), missing.size(), s.n, list);
    return 2;
  }
  chooseReference(s, o.reference.empty() ? s.plan.reference : o.reference);
  checkSampleTimes(s);
  computeErrors(s);

  std::string md = markdownTable(s);
  const Orders orders = convergenceOrders(s);
  const std::vector<std::vector<long>> fronts = paretoFronts(s);
  md += orders.md + cheapestAndFronts(s, fronts);

  StagedOutput out(s.dir);
  out.add("study.csv", csvTable(s));
  const std::string pivotMd = pivot.enabled ? pivotTables(s, pivot) : std::string();
  if (pivot.enabled) out.add("pivot.md", pivotMd);
  // Charts: gnuplot renders into temporary files that are committed with the tables.
  std::optional<PlotDir> tmp;
  std::vector<std::string> pngs;
  if (o.plots) {
    tmp.emplace(s.dir);
    md += "\n## Charts\n" + writeCharts(s, orders, fronts, tmp->path());
  }
  out.add("study.md", md);
  if (tmp)
    for (const auto& e : fs::directory_iterator(tmp->path()))
      if (e.path().extension() == ".png") pngs.push_back(e.path().filename().string());
  for (const auto& p : pngs) out.adopt(tmp->path() / p, p);
  out.commit();
  fmt::print("{}: {} cases, reference {}; wrote study.csv, study.md{}{}\n", s.dir.string(), s.n,
             s.refText, pivot.enabled ? ", pivot.md" : "",
             pngs.empty() ? "" : fmt::format(" and {} charts", pngs.size()));
  if (pivot.enabled) fmt::print("\n{}", pivotMd);
  return 0;
}

}  // namespace efgsim
