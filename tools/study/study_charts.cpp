// The charts of `study --collect`, rendered by gnuplot into a private directory: relative
// error against cost (cases and Pareto front) per metric, and against refinement per metric
// and numeric varied setting.
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

#include "tools/common/output_files.hpp"
#include "tools/study/chart_names.hpp"
#include "tools/study/spawn_logged.hpp"
#include "tools/study/study_collect.hpp"
#include "tools/study/study_report.hpp"

namespace efgsim::collect {
namespace fs = std::filesystem;
namespace {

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
  if (exe.empty())
    throw OutputError("gnuplot is not on PATH (apt-get install gnuplot-nox), or use --no-plots");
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

// Metric m's relative error against cost: every case but the reference, and the Pareto front.
std::string paretoChart(const StudyData& s, std::size_t m, const std::vector<long>& front,
                        const fs::path& tmp) {
  const std::string name = paretoChartName(m, s.metrics[m].text);
  std::ofstream all(tmp / fmt::format("pareto_{}.dat", m)),
      line(tmp / fmt::format("front_{}.dat", m));
  for (long k = 0; k < s.n; ++k) {
    const Error& e = s.errorOf(k, m);
    // Errors at round-off are drawn at the round-off floor (a log axis has no zero).
    if (k != s.refCase && std::isfinite(e.rel))
      all << fmt::format("{:.6g} {:.6g} {}\n", s.costOf(k), std::max(e.rel, kFloor), k);
  }
  for (long k : front)
    line << fmt::format("{:.6g} {:.6g}\n", s.costOf(k), std::max(s.errorOf(k, m).rel, kFloor));
  all.close();
  line.close();
  std::ofstream gp(tmp / "plot.gp");
  gp << "set terminal pngcairo size 900,600 font 'DejaVu Sans,11'\n"
     << "set output ARG1\n"
     << "set logscale xy\nset grid\nset format y '10^{%T}'\n"
     << "set xlabel 'wall time per case [s]'\nset ylabel 'relative error'\n"
     << "set title "
     << gpString(s.metrics[m].text +
                 ": error against cost (case numbers; line: Pareto front; round-off at 1e-16)")
     << " noenhanced\n"
     << "plot ARG2 using 1:2 with points pt 7 ps 1.2 title 'cases', \\\n"
     << "     '' using 1:2:3 with labels offset 1.2,0.6 notitle, \\\n"
     << "     ARG3 using 1:2 with lines lw 2 title 'Pareto front'\n";
  gp.close();
  runGnuplot(
      tmp / "plot.gp", tmp / "gnuplot.log",
      {tmp / name, tmp / fmt::format("pareto_{}.dat", m), tmp / fmt::format("front_{}.dat", m)});
  return fmt::format("\n![{} error against cost]({})\n", s.metrics[m].text, name);
}

// Metric m's relative error against variation d's refinement, one line per group of cases;
// no chart (and "") where no series has a point.
std::string convergenceChart(const StudyData& s, std::size_t m, std::size_t d,
                             const std::vector<Series>& series, const fs::path& tmp) {
  const std::string name = convergenceChartName(m, s.metrics[m].text, d, s.plan.vary[d].path);
  std::ofstream dat(tmp / "conv.dat");
  std::string plot;
  int index = 0;
  for (const Series& one : series) {
    if (one.points.empty()) continue;
    for (const auto& [h, e] : one.points) dat << fmt::format("{:.6g} {:.6g}\n", h, e);
    dat << "\n\n";
    plot += fmt::format("{}ARG2 index {} using 1:2 with linespoints pt 7 lw 2 title {} noenhanced",
                        plot.empty() ? "" : ", ", index++, gpString(one.label));
  }
  dat.close();
  if (plot.empty()) return "";
  const std::string& path = s.plan.vary[d].path;
  const bool count = spacing(path, 2.0) == 0.5;
  std::ofstream gp(tmp / "plot.gp");
  gp << "set terminal pngcairo size 900,600 font 'DejaVu Sans,11'\n"
     << "set output ARG1\n"
     << "set logscale xy\nset grid\nset format y '10^{%T}'\nset key bottom right\n"
     << "set xlabel " << gpString(count ? "1 / " + path : path)
     << " noenhanced\nset ylabel 'relative error'\n"
     << "set title " << gpString(s.metrics[m].text + " against " + path + " (orders in study.md)")
     << " noenhanced\n"
     << "plot " << plot << "\n";
  gp.close();
  runGnuplot(tmp / "plot.gp", tmp / "gnuplot.log", {tmp / name, tmp / "conv.dat"});
  return fmt::format("\n![{} against {}]({})\n", s.metrics[m].text, path, name);
}

}  // namespace

PlotDir::PlotDir(const fs::path& dir) {
  std::string made = (fs::absolute(dir) / ".plots-XXXXXX").string();
  if (!::mkdtemp(made.data()))
    throw OutputError("cannot create a directory in '" + dir.string() +
                      "': " + std::strerror(errno));
  path_ = made;
}

PlotDir::~PlotDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string writeCharts(const StudyData& s, const Orders& orders,
                        const std::vector<std::vector<long>>& fronts, const fs::path& tmp) {
  std::string charts;
  for (std::size_t m = 0; m < s.metrics.size(); ++m) charts += paretoChart(s, m, fronts[m], tmp);
  for (const auto& [key, series] : orders.convergence) {
    const auto [m, d] = key;
    charts += convergenceChart(s, m, d, series, tmp);
  }
  return charts;
}

}  // namespace efgsim::collect
