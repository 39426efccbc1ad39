#pragma once
// The stages of `study --collect` (study_report.hpp) and the data they pass on: the plan and
// its case results (study_report.cpp), the reference and each case's errors and cost, the
// tables (study_table.cpp), the observed orders, cheapest cases and Pareto fronts
// (study_orders.cpp) and the gnuplot charts (study_charts.cpp).
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "tools/study/case_run.hpp"
#include "tools/study/closed_form.hpp"
#include "tools/study/metric.hpp"
#include "tools/study/study_plan.hpp"

namespace efgsim::collect {

constexpr double kRoundOff = 1e-12;  // relative errors below this are round-off
constexpr double kFloor = 1e-16;     // where the charts draw errors at round-off

struct Error {
  double abs = NAN, rel = NAN;
};

// What the stages collect, in their order: loadStudy, chooseReference, computeErrors.
struct StudyData {
  std::filesystem::path dir;
  StudyPlan plan;
  std::vector<Metric> metrics;
  long n = 0;                     // cases
  std::vector<CaseResult> cases;  // [case]
  // The reference: the scene's closed form (closedRef, per case), a case (refCase) or a file.
  std::string refSpec, refText;
  long refCase = -1;
  bool closed = false;
  ClosedReference closedRef;
  std::vector<std::vector<double>> ref;  // [metric]: a case's or a file's values
  std::vector<std::vector<Error>> err;   // [case][metric]
  std::vector<double> cost;              // [case]: wall time of building and running [s]

  const CaseResult& at(long k) const { return cases[static_cast<std::size_t>(k)]; }
  const Error& errorOf(long k, std::size_t m) const { return err[static_cast<std::size_t>(k)][m]; }
  double costOf(long k) const { return cost[static_cast<std::size_t>(k)]; }
};

// Relative errors against the refinement measure h, for one group of cases.
struct Series {
  std::string label;
  std::vector<std::pair<double, double>> points;  // (h, relative error)
};

// The observed orders of convergence: their Markdown section and the series of the charts.
struct Orders {
  std::string md;
  std::map<std::pair<std::size_t, std::size_t>, std::vector<Series>> convergence;  // (metric, vary)
};

// study_table.cpp
std::string g(double x);  // 6 significant digits, "-" where not finite
std::string csvTable(const StudyData& s);
std::string markdownTable(const StudyData& s);  // the title, the table and the failed cases

// study_orders.cpp
bool numeric(const std::string& s, double& x);
double spacing(const std::string& path, double v);
Orders convergenceOrders(const StudyData& s);
std::vector<std::vector<long>> paretoFronts(const StudyData& s);  // [metric]: cases
std::string cheapestAndFronts(const StudyData& s, const std::vector<std::vector<long>>& fronts);

// study_charts.cpp
// A new directory in dir that no one else named (mkdtemp, mode 0700) for gnuplot's files,
// removed with everything in it when this goes.
class PlotDir {
 public:
  explicit PlotDir(const std::filesystem::path& dir);
  ~PlotDir();
  PlotDir(const PlotDir&) = delete;
  PlotDir& operator=(const PlotDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};
// Renders every chart into tmp; returns the Markdown that shows them.
std::string writeCharts(const StudyData& s, const Orders& orders,
                        const std::vector<std::vector<long>>& fronts,
                        const std::filesystem::path& tmp);

}  // namespace efgsim::collect
