#include "tools/history_writer.hpp"

#include <cerrno>
#include <cstring>
#include <fmt/format.h>
#include <iterator>
#include <unistd.h>

#include "tools/output_files.hpp"

namespace efgsim {

std::vector<std::string> HistoryWriter::columns(const Model& model) {
  std::vector<std::string> c{"t", "E_kin", "E_strain", "E_stop", "W_ext", "E_total",
                             "P_x", "P_y", "H_z"};
  for (const Beam& b : model.beams) {
    c.push_back(b.name + ".cm_x");
    c.push_back(b.name + ".cm_y");
  }
  for (const Beam& b : model.beams)
    for (const char* end : {"start", "end"})
      for (const char* q : {"x", "y", "phi"}) c.push_back(b.name + "." + end + "." + q);
  for (const Joint& j : model.joints)
    for (const char* q : {"xi", "xi_dot", "residual", "stop_force"}) c.push_back(j.name + "." + q);
  return c;
}

HistoryWriter::HistoryWriter(const std::filesystem::path& dir, const Model& model)
    : tmp_(dir / (".history.csv.tmp-" + std::to_string(::getpid()))), final_(dir / "history.csv") {
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) throw OutputError("cannot create '" + tmp_.string() + "': " + std::strerror(errno));
  std::string header;
  for (const auto& c : columns(model)) header += (header.empty() ? "" : ",") + c;
  header += "\n";
  if (std::fputs(header.c_str(), f_) < 0)
    throw OutputError("cannot write '" + final_.string() + "': " + std::strerror(errno));
}

HistoryWriter::~HistoryWriter() {
  if (f_) {
    std::fclose(f_);
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

std::vector<double> HistoryWriter::values(const State& s, const Observables& o) {
  std::vector<double> v{s.t, o.kinetic, o.strain, o.stop, o.work, o.total(),
                        o.momentum.x(), o.momentum.y(), o.angularMomentum};
  for (const auto& b : o.beams) v.insert(v.end(), {b.centreOfMass.x(), b.centreOfMass.y()});
  for (const auto& b : o.beams)
    v.insert(v.end(), {b.start[0], b.start[1], b.start[2], b.end[0], b.end[1], b.end[2]});
  for (const auto& j : o.joints) v.insert(v.end(), {j.xi, j.xiDot, j.residual, j.stopForce});
  return v;
}

void HistoryWriter::row(const State& s, const Observables& o) {
  // Round-trip precision: the history is compared bit for bit between runs.
  std::string line;
  for (double x : values(s, o)) fmt::format_to(std::back_inserter(line), "{}{:.17g}", line.empty() ? "" : ",", x);
  line += "\n";
  if (std::fputs(line.c_str(), f_) < 0)
    throw OutputError("cannot write '" + final_.string() + "': " + std::strerror(errno));
  ++rows_;
}

void HistoryWriter::finish() {
  const bool ok = std::fflush(f_) == 0 && ::fsync(::fileno(f_)) == 0;
  const int err = errno;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || !closed) {
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
    throw OutputError("cannot write '" + final_.string() + "': " + std::strerror(ok ? errno : err));
  }
  std::error_code ec;
  std::filesystem::rename(tmp_, final_, ec);
  if (ec) throw OutputError("cannot rename to '" + final_.string() + "': " + ec.message());
}

}  // namespace efgsim
