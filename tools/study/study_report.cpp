#include "tools/study/study_report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "render/image_output.hpp"
#include "tools/common/output_files.hpp"
#include "tools/scene/scene_loader.hpp"
#include "tools/study/case_run.hpp"
#include "tools/study/chart_names.hpp"
#include "tools/study/closed_form.hpp"
#include "tools/study/spawn_logged.hpp"
#include "tools/study/study_plan.hpp"


namespace efgsim {
namespace fs = std::filesystem;
namespace {

constexpr double kRoundOff = 1e-12;  // relative errors below this are round-off
constexpr double kFloor = 1e-16;     // where the charts draw errors at round-off

struct Error {
  double abs = NAN, rel = NAN;
};

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw SceneError(p.string(), "", "cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw SceneError(p.string(), "", std::string("not readable JSON: ") + e.what());
  }
}

CaseResult readCase(const fs::path& file) {
  try {
    return caseFromJson(readJson(file));
  } catch (const SceneError&) {
    throw;
  } catch (const std::exception& e) {
    throw SceneError(file.string(), "", std::string("not a case result: ") + e.what());
  }
}

// A case.json in DIR/cases/case_K must be case K's result for this plan: its case number,
// overrides and metrics are the plan's (a file copied from another case or study is refused).
CaseResult readPlanCase(const fs::path& file, const StudyPlan& plan, long k) {
  const nlohmann::json j = readJson(file);
  const auto field = [&](const char* name) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(name))
      throw SceneError(file.string(), name, "missing: the file is not a case result of efgsim study --only");
    return j[name];
  };
  if (field("case") != nlohmann::json(k))
    throw SceneError(file.string(), "case", fmt::format("is {}: this is not the result of case {}", field("case").dump(), k));
  if (field("sets") != nlohmann::json(plan.caseSets(k)))
    throw SceneError(file.string(), "sets", fmt::format("are {}, but case {} of {} has {}", field("sets").dump(), k,
                                                        plan.scene, nlohmann::json(plan.caseSets(k)).dump()));
  if (field("metrics") != nlohmann::json(plan.metrics))
    throw SceneError(file.string(), "metrics", fmt::format("are {}, but the study measures {}", field("metrics").dump(),
                                                           nlohmann::json(plan.metrics).dump()));
  try {
    return caseFromJson(j);
  } catch (const std::exception& e) {
    throw SceneError(file.string(), "", std::string("not a case result: ") + e.what());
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

std::string g(double x) { return std::isfinite(x) ? fmt::format("{:.6g}", x) : "-"; }

// A gnuplot string of any text (a metric, a setting from a study.json): double-quoted with
// \\, \" and \n escaped, so that no character ends the string and the rest is read as commands
// (gnuplot's system() runs a shell).
std::string gpString(const std::string& text) {
  std::string q = "\"";
  for (char c : text) {
    if (c == '\\' || c == '"') q += '\\';
    q += c == '\n' ? std::string("\\n") : std::string(1, c);
  }
  return q + "\"";
}

// The files' paths reach gnuplot as ARG1, ARG2, ... (gnuplot -c), never inside its script, so
// that no quote in an output directory's name is read as gnuplot syntax; they are absolute, so
// that none starts with '<' or '|' (gnuplot's pipes through a shell).
void runGnuplot(const fs::path& script, const fs::path& log, const std::vector<fs::path>& files) {
  const std::string exe = findGnuplot();
  if (exe.empty()) throw OutputError("gnuplot is not on PATH (apt-get install gnuplot-nox), or use --no-plots");
  std::vector<std::string> args{"-c", script.string()};
  for (const auto& f : files) args.push_back(f.string());
  int error = 0;
  const pid_t pid = spawnLogged(exe, args, log.string(), error);
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string msg = pid < 0 ? std::strerror(error) : readLog(log.string());
    throw OutputError("gnuplot failed on " + script.string() + ": " + msg);
  }
}

}  // namespace

std::string findGnuplot() { return render::findOnPath("gnuplot"); }

int collectStudy(const CollectOptions& o) {
  const fs::path dir = o.dir;
  const StudyPlan plan = [&] {
    try {
      return StudyPlan::fromJson(readJson(dir / "study.json"));
    } catch (const SceneError&) {
      throw;
    } catch (const std::exception& e) {
      throw SceneError((dir / "study.json").string(), "", std::string("not a study plan: ") + e.what());
    }
  }();
  if (o.plots && findGnuplot().empty())
    throw OutputError("gnuplot is not on PATH (apt-get install gnuplot-nox), or use --no-plots");
  std::vector<Metric> metrics;
  for (const auto& m : plan.metrics) metrics.push_back(Metric::parse(m));
  const long n = plan.caseCount();
  std::vector<CaseResult> cases(static_cast<std::size_t>(n));
  std::vector<long> missing;
  for (long k = 0; k < n; ++k) {
    const fs::path f = fs::path(caseDir(dir.string(), k)) / "case.json";
    if (!fs::exists(f)) {
      missing.push_back(k);
      continue;
    }
    CaseResult& c = cases[static_cast<std::size_t>(k)] = readPlanCase(f, plan, k);
    for (std::size_t m = 0; m < metrics.size(); ++m) {
      const std::size_t want = metrics[m].kind == Metric::Kind::Rms ? kRmsIntervals + 1 : 1;
      if (c.missing[m].empty() && c.values[m].size() != want)
        throw SceneError(f.string(), "", fmt::format("metric {} has {} values, not {}", metrics[m].text, c.values[m].size(), want));
    }
  }
  if (!missing.empty()) {
    std::string list;
    for (long k : missing) list += (list.empty() ? "" : ", ") + std::to_string(k);
    fmt::print(stderr, "efgsim study: {}: {} of {} cases have no result yet (case {}); run them first\n",
               dir.string(), missing.size(), n, list);
    return 2;
  }

  // The reference: a closed form in the scene, the finest (last) case, a given case or file.
  const std::string refSpec = o.reference.empty() ? plan.reference : o.reference;
  std::vector<std::vector<double>> ref(metrics.size());
  std::string refText;
  long refCase = -1;
  bool closed = refSpec == "closed";
  ClosedReference closedRef;
  if (refSpec == "auto" || closed) {
    closedRef = closedReference(plan, metrics);
    if (closed && !closedRef.applies())
      throw closedRefused(closedRef);
    closed = closedRef.applies();
  }
  if (closed) {
    refText = "the scene's closed form, " + closedRef.source;
  } else if (refSpec == "auto" || refSpec == "finest" || refSpec.rfind("case:", 0) == 0) {
    refCase = n - 1;
    if (refSpec.rfind("case:", 0) == 0) {
      double x = 0;
      if (!numeric(refSpec.substr(5), x) || x < 0 || x >= static_cast<double>(n) || x != std::floor(x))
        throw SceneError("--reference " + refSpec, "", fmt::format("expected case:K with K in 0..{}", n - 1));
      refCase = static_cast<long>(x);
    }
    const CaseResult& r = cases[static_cast<std::size_t>(refCase)];
    if (!r.ok) throw SceneError("--reference " + refSpec, "", fmt::format("the reference case {} failed: {}", refCase, r.message));
    ref = r.values;
    refText = fmt::format("case {} ({}){}", refCase, fmt::join(plan.caseValues(refCase), ", "),
                          refCase == n - 1 ? ", the finest: the last case of the cross product" : "");
    if (refSpec == "auto" && closedRef.inScene)
      refText += fmt::format(" (the scene's closed form does not apply: {})", closedRef.why);
  } else {
    fs::path f = refSpec;
    if (fs::is_directory(f)) f /= "case.json";
    // Matched by metric name; an rms metric also needs the same sample times (t_end).
    const CaseResult r = readCase(f);
    if (!r.ok) throw SceneError(f.string(), "", "the reference run failed: " + r.message);
    for (std::size_t m = 0; m < metrics.size(); ++m) {
      const auto it = std::find(r.metrics.begin(), r.metrics.end(), metrics[m].text);
      if (it == r.metrics.end())
        throw SceneError(f.string(), "", "the reference run did not measure " + metrics[m].text +
                                             " (it measured " + fmt::format("{}", fmt::join(r.metrics, ", ")) + ")");
      const std::size_t i = static_cast<std::size_t>(it - r.metrics.begin());
      if (!r.missing[i].empty()) throw SceneError(f.string(), "", metrics[m].text + ": " + r.missing[i]);
      ref[m] = r.values[i];
    }
    refText = "the run in " + f.string();
  }

  // An rms metric compares samples at the same times: every case must share the t_end.
  for (std::size_t m = 0; m < metrics.size(); ++m) {
    if (metrics[m].kind != Metric::Kind::Rms) continue;
    const double t0 = cases[0].tEnd;
    for (long k = 0; k < n; ++k)
      if (cases[static_cast<std::size_t>(k)].tEnd != t0)
        throw SceneError(plan.scene, "solver.t_end", fmt::format("{}: cases end at different times ({} and {})", metrics[m].text, t0, cases[static_cast<std::size_t>(k)].tEnd));
    if (!closed && refCase < 0) {
      fs::path f = refSpec;
      if (fs::is_directory(f)) f /= "case.json";
      if (readCase(f).tEnd != t0)
        throw SceneError(f.string(), "solver.t_end", fmt::format("{}: the reference run ends at {}, the cases at {}", metrics[m].text, readCase(f).tEnd, t0));
    }
  }

  // Errors and costs.
  const std::size_t M = metrics.size();
  std::vector<std::vector<Error>> err(static_cast<std::size_t>(n), std::vector<Error>(M));
  std::vector<double> cost(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) {
    const CaseResult& r = cases[static_cast<std::size_t>(k)];
    cost[static_cast<std::size_t>(k)] = r.wallBuild + r.wallRun;
    for (std::size_t m = 0; m < M; ++m)
      if (r.missing[m].empty())
        err[static_cast<std::size_t>(k)][m] =
            error(metrics[m], r.values[m], closed ? std::vector<double>{closedRef.values[static_cast<std::size_t>(k)][m]} : ref[m]);
  }

  // study.csv
  std::string csv = "case";
  for (const auto& v : plan.vary) csv += "," + v.path;
  for (const Metric& m : metrics) csv += fmt::format(",{0},{0}:error,{0}:relative_error", m.text);
  csv += ",status,wall_build_s,wall_run_s,wall_s,steps,rhs_evaluations,newton_iterations,unknowns\n";
  for (long k = 0; k < n; ++k) {
    const CaseResult& r = cases[static_cast<std::size_t>(k)];
    csv += std::to_string(k);
    for (const auto& v : plan.caseValues(k)) csv += "," + v;
    for (std::size_t m = 0; m < M; ++m) {
      const bool scalar = metrics[m].kind != Metric::Kind::Rms && r.values[m].size() == 1;
      csv += fmt::format(",{},{},{}", scalar ? fmt::format("{:.17g}", r.values[m][0]) : std::string(),
                         fmt::format("{:.17g}", err[static_cast<std::size_t>(k)][m].abs),
                         fmt::format("{:.17g}", err[static_cast<std::size_t>(k)][m].rel));
    }
    csv += fmt::format(",{},{:.6g},{:.6g},{:.6g},{},{},{},{}\n", r.ok ? "ok" : "failed", r.wallBuild, r.wallRun,
                       cost[static_cast<std::size_t>(k)], r.steps, r.rhsEvaluations, r.iterations, r.unknowns);
  }

  // study.md
  std::string md = fmt::format("# Study of {}\n\n{} cases; reference: {}.\n\n", plan.scene, n, refText);
  if (!plan.sets.empty()) md += fmt::format("Every case: `--set {}`.\n\n", fmt::join(plan.sets, " "));
  md += "| case |";
  for (const auto& v : plan.vary) md += " " + v.path + " |";
  for (const Metric& m : metrics) md += fmt::format(" {} | rel. error |", m.kind == Metric::Kind::Rms ? m.text + " (abs. error)" : m.text);
  md += " wall [s] | steps | RHS evals | unknowns |\n|---|";
  for (std::size_t i = 0; i < plan.vary.size() + 2 * M + 4; ++i) md += "---|";
  md += "\n";
  for (long k = 0; k < n; ++k) {
    const CaseResult& r = cases[static_cast<std::size_t>(k)];
    md += fmt::format("| {}{} |", k, k == refCase ? " (ref.)" : "");
    for (const auto& v : plan.caseValues(k)) md += " " + v + " |";
    for (std::size_t m = 0; m < M; ++m) {
      const Error& e = err[static_cast<std::size_t>(k)][m];
      if (!r.missing[m].empty())
        md += fmt::format(" {} | - |", r.missing[m]);
      else
        md += fmt::format(" {} | {} |", metrics[m].kind == Metric::Kind::Rms ? g(e.abs) : fmt::format("{:.10g}", r.values[m][0]), g(e.rel));
    }
    md += fmt::format(" {:.4g} | {} | {} | {} |\n", cost[static_cast<std::size_t>(k)], r.steps, r.rhsEvaluations, r.unknowns);
  }
  for (long k = 0; k < n; ++k)
    if (!cases[static_cast<std::size_t>(k)].ok)
      md += fmt::format("\nCase {} failed: {}\n", k, cases[static_cast<std::size_t>(k)].message);

  // Observed order of convergence, per metric and numeric varied setting, within groups of
  // cases that agree on every other setting.
  struct Series {
    std::string label;
    std::vector<std::pair<double, double>> points;  // (h, relative error)
  };
  std::map<std::pair<std::size_t, std::size_t>, std::vector<Series>> convergence;  // (metric, vary)
  md += "\n## Observed order of convergence\n\np = log(e_i / e_i+1) / log(h_i / h_i+1) between successive refinements, h the setting (1/n for counts), and the least-squares fit of log e against log h; the reference case and errors at round-off (below 1e-12) are left out.\n";
  for (std::size_t d = 0; d < plan.vary.size(); ++d) {
    bool allNumeric = plan.vary[d].values.size() >= 2;
    double x = 0;
    for (const auto& v : plan.vary[d].values) allNumeric = allNumeric && numeric(v, x);
    if (!allNumeric) continue;
    std::map<std::string, std::vector<long>> groups;
    for (long k = 0; k < n; ++k) {
      auto vals = plan.caseValues(k);
      std::string others;
      for (std::size_t i = 0; i < vals.size(); ++i)
        if (i != d) others += (others.empty() ? "" : ", ") + plan.vary[i].path + " = " + vals[i];
      groups[others].push_back(k);
    }
    for (std::size_t m = 0; m < M; ++m) {
      for (const auto& [others, ks] : groups) {
        Series s;
        s.label = others.empty() ? plan.vary[d].path : others;
        std::string orders;
        for (long k : ks) {
          const Error& e = err[static_cast<std::size_t>(k)][m];
          numeric(plan.caseValues(k)[d], x);
          // Errors at round-off say nothing about the order.
          if (k != refCase && std::isfinite(e.rel) && e.rel > kRoundOff) s.points.push_back({spacing(plan.vary[d].path, x), e.rel});
        }
        std::sort(s.points.begin(), s.points.end(), [](auto& a, auto& b) { return a.first > b.first; });
        if (s.points.size() >= 2) {  // least-squares slope of log e against log h
          double sx = 0, sy = 0, sxx = 0, sxy = 0;
          const double np = static_cast<double>(s.points.size());
          for (const auto& [h, e] : s.points) {
            sx += std::log(h), sy += std::log(e), sxx += std::log(h) * std::log(h), sxy += std::log(h) * std::log(e);
          }
          s.label += fmt::format(" (fit p = {:.2f})", (np * sxy - sx * sy) / (np * sxx - sx * sx));
        }
        for (std::size_t i = 0; i + 1 < s.points.size(); ++i) {
          const double p = std::log(s.points[i].second / s.points[i + 1].second) /
                           std::log(s.points[i].first / s.points[i + 1].first);
          orders += (orders.empty() ? "" : ", ") + fmt::format("{:.2f}", p);
        }
        const auto fit = s.label.rfind("(fit");
        md += fmt::format("\n- {} against {}{}: {}{}", metrics[m].text, plan.vary[d].path,
                          others.empty() ? "" : " (" + others + ")", orders.empty() ? "too few points above round-off" : orders,
                          fit == std::string::npos ? std::string() : fmt::format(" {}", s.label.substr(fit)));
        convergence[{m, d}].push_back(std::move(s));
      }
    }
  }
  md += "\n";

  // The cheapest case reaching each error level, and the Pareto front (error against wall time).
  md += "\n## Cheapest case reaching an error level (wall time)\n\n| metric | 1 % | 0.1 % | 0.01 % |\n|---|---|---|---|\n";
  for (std::size_t m = 0; m < M; ++m) {
    md += "| " + metrics[m].text + " |";
    for (double level : {1e-2, 1e-3, 1e-4}) {
      long best = -1;
      for (long k = 0; k < n; ++k) {
        const Error& e = err[static_cast<std::size_t>(k)][m];
        if (k != refCase && e.rel <= level && (best < 0 || cost[static_cast<std::size_t>(k)] < cost[static_cast<std::size_t>(best)])) best = k;
      }
      md += best < 0 ? std::string(" none |")
                     : fmt::format(" case {} ({}): {} s, error {} |", best, fmt::join(plan.caseValues(best), ", "),
                                   g(cost[static_cast<std::size_t>(best)]), g(err[static_cast<std::size_t>(best)][m].rel));
    }
    md += "\n";
  }
  std::vector<std::vector<long>> fronts(M);
  for (std::size_t m = 0; m < M; ++m) {
    std::vector<long> ks;
    for (long k = 0; k < n; ++k)
      if (k != refCase && std::isfinite(err[static_cast<std::size_t>(k)][m].rel)) ks.push_back(k);
    std::sort(ks.begin(), ks.end(), [&](long a, long b) { return cost[static_cast<std::size_t>(a)] < cost[static_cast<std::size_t>(b)]; });
    double best = INFINITY;
    for (long k : ks)
      if (err[static_cast<std::size_t>(k)][m].rel < best) {
        best = err[static_cast<std::size_t>(k)][m].rel;
        fronts[m].push_back(k);
      }
    md += fmt::format("\nPareto front of {} (no case is both cheaper and more accurate): cases {}.\n", metrics[m].text,
                      fmt::join(fronts[m], ", "));
  }

  StagedOutput out(dir);
  out.add("study.csv", csv);
  // Charts: gnuplot renders into temporary files that are committed with the tables.
  // A new directory that no one else named (mkdtemp, mode 0700), for gnuplot's files.
  fs::path tmp;
  struct TmpDir {
    fs::path p;
    ~TmpDir() {
      std::error_code ec;
      if (!p.empty()) fs::remove_all(p, ec);
    }
  } guard;
  if (o.plots) {
    std::string made = (fs::absolute(dir) / ".plots-XXXXXX").string();
    if (!::mkdtemp(made.data()))
      throw OutputError("cannot create a directory in '" + dir.string() + "': " + std::strerror(errno));
    guard.p = tmp = made;
    std::string charts;
    for (std::size_t m = 0; m < M; ++m) {
      const std::string name = paretoChartName(m, metrics[m].text);
      std::ofstream all(tmp / fmt::format("pareto_{}.dat", m)), front(tmp / fmt::format("front_{}.dat", m));
      for (long k = 0; k < n; ++k) {
        const Error& e = err[static_cast<std::size_t>(k)][m];
        // Errors at round-off are drawn at the round-off floor (a log axis has no zero).
        if (k != refCase && std::isfinite(e.rel))
          all << fmt::format("{:.6g} {:.6g} {}\n", cost[static_cast<std::size_t>(k)], std::max(e.rel, kFloor), k);
      }
      for (long k : fronts[m])
        front << fmt::format("{:.6g} {:.6g}\n", cost[static_cast<std::size_t>(k)], std::max(err[static_cast<std::size_t>(k)][m].rel, kFloor));
      all.close();
      front.close();
      std::ofstream gp(tmp / "plot.gp");
      gp << "set terminal pngcairo size 900,600 font 'DejaVu Sans,11'\n"
         << "set output ARG1\n"
         << "set logscale xy\nset grid\nset format y '10^{%T}'\n"
         << "set xlabel 'wall time per case [s]'\nset ylabel 'relative error'\n"
         << "set title " << gpString(metrics[m].text + ": error against cost (case numbers; line: Pareto front; round-off at 1e-16)") << " noenhanced\n"
         << "plot ARG2 using 1:2 with points pt 7 ps 1.2 title 'cases', \\\n"
         << "     '' using 1:2:3 with labels offset 1.2,0.6 notitle, \\\n"
         << "     ARG3 using 1:2 with lines lw 2 title 'Pareto front'\n";
      gp.close();
      runGnuplot(tmp / "plot.gp", tmp / "gnuplot.log",
                 {tmp / name, tmp / fmt::format("pareto_{}.dat", m), tmp / fmt::format("front_{}.dat", m)});
      charts += fmt::format("\n![{} error against cost]({})\n", metrics[m].text, name);
    }
    for (const auto& [key, series] : convergence) {
      const auto [m, d] = key;
      const std::string name = convergenceChartName(m, metrics[m].text, d, plan.vary[d].path);
      std::ofstream dat(tmp / "conv.dat");
      std::string plot;
      int index = 0;
      for (const Series& s : series) {
        if (s.points.empty()) continue;
        for (const auto& [h, e] : s.points) dat << fmt::format("{:.6g} {:.6g}\n", h, e);
        dat << "\n\n";
        plot += fmt::format("{}ARG2 index {} using 1:2 with linespoints pt 7 lw 2 title {} noenhanced", plot.empty() ? "" : ", ",
                            index++, gpString(s.label));
      }
      dat.close();
      if (plot.empty()) continue;
      const bool count = spacing(plan.vary[d].path, 2.0) == 0.5;
      std::ofstream gp(tmp / "plot.gp");
      gp << "set terminal pngcairo size 900,600 font 'DejaVu Sans,11'\n"
         << "set output ARG1\n"
         << "set logscale xy\nset grid\nset format y '10^{%T}'\nset key bottom right\n"
         << "set xlabel " << gpString(count ? "1 / " + plan.vary[d].path : plan.vary[d].path) << " noenhanced\nset ylabel 'relative error'\n"
         << "set title " << gpString(metrics[m].text + " against " + plan.vary[d].path + " (orders in study.md)") << " noenhanced\n"
         << "plot " << plot << "\n";
      gp.close();
      runGnuplot(tmp / "plot.gp", tmp / "gnuplot.log", {tmp / name, tmp / "conv.dat"});
      charts += fmt::format("\n![{} against {}]({})\n", metrics[m].text, plan.vary[d].path, name);
    }
    md += "\n## Charts\n" + charts;
  }
  out.add("study.md", md);
  std::vector<std::string> pngs;
  if (o.plots)
    for (const auto& e : fs::directory_iterator(tmp))
      if (e.path().extension() == ".png") pngs.push_back(e.path().filename().string());
  for (const auto& p : pngs) out.adopt(tmp / p, p);
  out.commit();
  fmt::print("{}: {} cases, reference {}; wrote study.csv, study.md{}\n", dir.string(), n, refText,
             pngs.empty() ? "" : fmt::format(" and {} charts", pngs.size()));
  return 0;
}

}  // namespace efgsim
