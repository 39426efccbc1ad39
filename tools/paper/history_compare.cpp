// Compares history.csv files against a reference run: the values of chosen columns at chosen
// times, and the largest and RMS distance from the reference over the run (the reference is
// interpolated linearly to each file's rows). Prints a markdown table.
//   history_compare REF.csv A.csv [B.csv ...] --x spaghetti.end.x --y spaghetti.end.y --at 2.5,5
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "tools/common/exit_status.hpp"

namespace {

struct History {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error("no column '" + name + "'");
    return static_cast<int>(it - header.begin());
  }
  // Linear interpolation of column c at time t (rows sorted by t).
  double at(int c, double t) const {
    auto it = std::lower_bound(rows.begin(), rows.end(), t,
                               [](const std::vector<double>& r, double v) { return r[0] < v; });
    if (it == rows.begin()) return (*it)[c];
    if (it == rows.end()) return rows.back()[c];
    const auto& b = *it;
    const auto& a = *(it - 1);
    const double s = (t - a[0]) / (b[0] - a[0]);
    return a[c] + s * (b[c] - a[c]);
  }
};

History read(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  History h;
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) h.header.push_back(c);
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) r.push_back(std::stod(c));
    if (r.size() != h.header.size()) throw std::runtime_error("ragged row in " + path);
    h.rows.push_back(std::move(r));
  }
  return h;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Distance of history.csv trajectories from a reference run"};
  std::vector<std::string> files;
  std::string xc, yc;
  std::vector<double> times;
  std::vector<std::string> labels;
  app.add_option("files", files, "REF.csv then the files to compare")->required()->expected(2, -1);
  app.add_option("--x", xc, "Column of the x coordinate")->required();
  app.add_option("--y", yc, "Column of the y coordinate")->required();
  app.add_option("--at", times, "Times at which to print the point")->delimiter(',');
  app.add_option("--labels", labels, "Row labels, one per file (REF first)")->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<History> h;
    for (const auto& f : files) h.push_back(read(f));
    const History& ref = h[0];
    const int rx = ref.column(xc), ry = ref.column(yc);
    std::string head = "| run |";
    std::string rule = "|---|";
    for (double t : times) {
      head += fmt::format(" ({}, {}) at t = {:g} |", xc, yc, t);
      rule += "---:|";
    }
    head += " max distance from reference | RMS distance |";
    rule += "---:|---:|";
    fmt::print("{}\n{}\n", head, rule);
    for (std::size_t k = 0; k < h.size(); ++k) {
      const int x = h[k].column(xc), y = h[k].column(yc);
      std::string line = "| " + (k < labels.size() ? labels[k] : files[k]) + " |";
      for (double t : times)
        line += fmt::format(" ({:.5f}, {:.5f}) |", h[k].at(x, t), h[k].at(y, t));
      double maxd = 0.0, sum = 0.0;
      for (const auto& r : h[k].rows) {
        const double d = std::hypot(r[x] - ref.at(rx, r[0]), r[y] - ref.at(ry, r[0]));
        maxd = std::max(maxd, d);
        sum += d * d;
      }
      line += fmt::format(" {:.3e} | {:.3e} |", maxd,
                          std::sqrt(sum / static_cast<double>(h[k].rows.size())));
      fmt::print("{}\n", line);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "history_compare: {}\n", e.what());
    return efgsim::kExitInput;
  }
  return efgsim::kExitDone;
}
