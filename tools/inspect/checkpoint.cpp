#include "tools/inspect/checkpoint.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tools/output_files.hpp"

namespace efgsim {
namespace {

using nlohmann::json;
constexpr const char* kFormat = "efgsim-checkpoint";
constexpr int kVersion = 1;

// A double as a C99 hex float ("0x1.8p+1"): exact, and read back exactly by strtod.
std::string hex(double x) { return fmt::format("{:a}", x); }

double unhex(const json& j, const char* what) {
  if (!j.is_string()) throw CheckpointError(std::string(what) + ": expected a hex-float string");
  const std::string& s = j.get_ref<const std::string&>();
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    throw CheckpointError(std::string(what) + ": '" + s + "' is not a number");
  return x;
}

json vec(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(hex(v[i]));
  return a;
}

Eigen::VectorXd unvec(const json& j, const char* what) {
  if (!j.is_array()) throw CheckpointError(std::string(what) + ": expected an array");
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = unhex(j[i], what);
  return v;
}

const json& field(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) throw CheckpointError(std::string("missing '") + key + "'");
  return j.at(key);
}

long integer(const json& j, const char* key) {
  const json& v = field(j, key);
  if (!v.is_number_integer()) throw CheckpointError(std::string(key) + ": expected an integer");
  return v.get<long>();
}

}  // namespace

void writeCheckpoint(const std::filesystem::path& path, const Checkpoint& c) {
  json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["scene_file"] = c.sceneFile;
  j["scene_text"] = c.sceneText;
  j["sets"] = c.sets;
  j["state"] = {{"t", hex(c.state.t)},
                {"step", c.state.step},
                {"work", hex(c.state.work)},
                {"q", vec(c.state.q)},
                {"qdot", vec(c.state.qdot)}};
  json contacts = json::array();
  for (const Contact& k : c.memo.contacts)
    contacts.push_back({{"joint", k.joint},
                        {"side", k.side},
                        {"t_start", hex(k.tStart)},
                        {"t_end", hex(k.tEnd)},
                        {"peak_force", hex(k.peakForce)}});
  j["simulator"] = {{"h", hex(c.memo.h)},
                    {"t_base", hex(c.memo.tBase)},
                    {"step_base", c.memo.stepBase},
                    {"rejected", c.memo.rejected},
                    {"substeps", c.memo.substeps},
                    {"rhs_evaluations", c.memo.rhsEvaluations},
                    {"started", c.memo.started},
                    {"energy0", hex(c.memo.energy0)},
                    {"max_work", hex(c.memo.maxWork)},
                    {"start_work", hex(c.memo.startWork)},
                    {"contacts", contacts},
                    {"open", c.memo.open}};
  j["energy_history"] = {{"stride", c.energyStride},
                         {"scale", hex(c.energyScale)},
                         {"energy", c.energy},
                         {"steps", c.energySteps}};
  const std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
  if (path.filename().empty()) throw OutputError("save: '" + path.string() + "' names no file");
  StagedOutput out(dir);
  out.add(path.filename().string(), j.dump(1, ' ', false, json::error_handler_t::replace) + "\n");
  out.commit();
}

Checkpoint readCheckpoint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path.string() + ": cannot open the checkpoint");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    const json j = json::parse(text.str());
    if (!j.is_object() || j.value("format", "") != kFormat)
      throw CheckpointError("not an efgsim checkpoint (no \"format\": \"efgsim-checkpoint\")");
    if (integer(j, "version") != kVersion)
      throw CheckpointError(fmt::format("version {} (this efgsim reads version {})",
                                        integer(j, "version"), kVersion));
    Checkpoint c;
    c.sceneFile = field(j, "scene_file").get<std::string>();
    c.sceneText = field(j, "scene_text").get<std::string>();
    c.sets = field(j, "sets").get<std::vector<std::string>>();
    const json& s = field(j, "state");
    c.state.t = unhex(field(s, "t"), "state.t");
    c.state.step = integer(s, "step");
    c.state.work = unhex(field(s, "work"), "state.work");
    c.state.q = unvec(field(s, "q"), "state.q");
    c.state.qdot = unvec(field(s, "qdot"), "state.qdot");
    if (c.state.q.size() != c.state.qdot.size())
      throw CheckpointError("state.q and state.qdot differ in length");
    const json& m = field(j, "simulator");
    c.memo.h = unhex(field(m, "h"), "simulator.h");
    c.memo.tBase = unhex(field(m, "t_base"), "simulator.t_base");
    c.memo.stepBase = integer(m, "step_base");
    c.memo.rejected = integer(m, "rejected");
    c.memo.substeps = integer(m, "substeps");
    c.memo.rhsEvaluations = integer(m, "rhs_evaluations");
    if (!field(m, "started").is_boolean()) throw CheckpointError("simulator.started: expected true or false");
    c.memo.started = field(m, "started").get<bool>();
    c.memo.energy0 = unhex(field(m, "energy0"), "simulator.energy0");
    c.memo.maxWork = unhex(field(m, "max_work"), "simulator.max_work");
    c.memo.startWork = unhex(field(m, "start_work"), "simulator.start_work");
    for (const json& k : field(m, "contacts")) {
      Contact ct;
      ct.joint = static_cast<int>(integer(k, "joint"));
      ct.side = static_cast<int>(integer(k, "side"));
      ct.tStart = unhex(field(k, "t_start"), "contact.t_start");
      ct.tEnd = unhex(field(k, "t_end"), "contact.t_end");
      ct.peakForce = unhex(field(k, "peak_force"), "contact.peak_force");
      c.memo.contacts.push_back(ct);
    }
    c.memo.open = field(m, "open").get<std::vector<int>>();
    const json& e = field(j, "energy_history");
    c.energyStride = integer(e, "stride");
    c.energyScale = unhex(field(e, "scale"), "energy_history.scale");
    c.energy = field(e, "energy").get<std::vector<float>>();
    c.energySteps = field(e, "steps").get<std::vector<long>>();
    return c;
  } catch (const CheckpointError& e) {
    throw CheckpointError(path.string() + ": " + e.what());
  } catch (const json::exception& e) {
    throw CheckpointError(path.string() + ": not a readable checkpoint: " + e.what());
  }
}

}  // namespace efgsim
