// `load` refuses a checkpoint that no run of its scene can have written (tools/inspect,
// checkCheckpoint): each field of a real checkpoint is corrupted in turn, and the load must fail
// naming that field and the file, leaving the session as it was.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tools/inspect/session.hpp"

namespace efgsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string tempFile(const std::string& name) {
  // One name per test and process: ctest runs this file's tests in parallel, and two of them
  // wrote "corrupt.json" at once (a checkpoint read back empty, seen in a fresh-clone CI run).
  const std::string test = testing::UnitTest::GetInstance()->current_test_info()->name();
  return (fs::path(testing::TempDir()) /
          ("efgsim_checkpoint_" + test + "_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

json readJson(const std::string& file) {
  std::ifstream in(file);
  return json::parse(in);
}

void writeJson(const std::string& file, const json& j) {
  std::ofstream(file) << j.dump(1);
}

std::string hex(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", x);
  return buf;
}

double unhex(const json& j) {
  return std::strtod(j.get<std::string>().c_str(), nullptr);
}

struct Corruption {
  const char* what;   // for the failure message
  const char* field;  // the field the refusal must name
  std::function<void(json&)> apply;
};

// Loads each corrupted copy of `good` into `session` and expects a refusal naming the field
// and the file, with the session unchanged.
void expectEachRefused(InspectSession& session, const json& good,
                       const std::vector<Corruption>& table) {
  const std::string file = tempFile("corrupt.json");
  // The uncorrupted copy loads: the refusals below are the corruptions'.
  writeJson(file, good);
  ASSERT_NO_THROW(session.load(file));
  session.step(1);
  const State before = session.state();
  for (const Corruption& c : table) {
    json j = good;
    c.apply(j);
    writeJson(file, j);
    try {
      session.load(file);
      ADD_FAILURE() << c.what << ": loaded";
    } catch (const CheckpointError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.field), std::string::npos) << c.what << ": " << msg;
      EXPECT_NE(msg.find(file), std::string::npos) << c.what << ": " << msg;
    }
    EXPECT_EQ(session.state().step, before.step) << c.what;
    EXPECT_EQ(session.state().t, before.t) << c.what;
  }
  fs::remove(file);
}

TEST(CheckpointLoad, EveryCorruptedFieldIsRefusedByName) {
  // A run with an engaged end stop: the checkpoint holds an open contact.
  InspectSession s(test::scenepath("translational_joint.toml"), {}, nullptr);
  for (int k = 0; k < 5000 && s.dynamics().stopSide(0, s.state().q) == 0; ++k)
    ASSERT_EQ(s.step(1).steps, 1);
  ASSERT_NE(s.dynamics().stopSide(0, s.state().q), 0);
  const std::string saved = tempFile("good.json");
  s.save(saved);
  const json good = readJson(saved);
  fs::remove(saved);
  const int xi = s.model().joints[0].xi;
  const double dt = s.simulator().dt();
  ASSERT_GE(good["simulator"]["open"][0].get<int>(), 0)
      << "the checkpoint should hold an open contact";

  const std::vector<Corruption> table = {
      {"t NaN", "state.t", [](json& j) { j["state"]["t"] = "nan"; }},
      {"t negative", "state.t", [](json& j) { j["state"]["t"] = hex(-1.0); }},
      {"t past t_end", "state.t", [](json& j) { j["state"]["t"] = hex(1e3); }},
      {"t off the step grid", "state.t",
       [dt](json& j) { j["state"]["t"] = hex(unhex(j["state"]["t"]) + 0.5 * dt); }},
      {"step not the one t ends", "state.t",
       [](json& j) { j["state"]["step"] = j["state"]["step"].get<long>() + 7; }},
      {"step negative", "state.step", [](json& j) { j["state"]["step"] = -3; }},
      {"work infinite", "state.work", [](json& j) { j["state"]["work"] = "inf"; }},
      {"q NaN", "state.q[0]", [](json& j) { j["state"]["q"][0] = "nan"; }},
      {"q and qdot shorter", "state.q",
       [](json& j) {
         j["state"]["q"].erase(j["state"]["q"].size() - 1);
         j["state"]["qdot"].erase(j["state"]["qdot"].size() - 1);
       }},
      {"qdot NaN", "state.qdot[2]", [](json& j) { j["state"]["qdot"][2] = "nan"; }},
      {"xi 1024 on the 20-long rail", "state.q",
       [xi](json& j) { j["state"]["q"][xi] = hex(1024.0); }},
      {"t_base 2^30", "simulator.t_base",
       [](json& j) { j["simulator"]["t_base"] = hex(1073741824.0); }},
      {"t_base NaN", "simulator.t_base", [](json& j) { j["simulator"]["t_base"] = "nan"; }},
      {"step_base negative", "simulator.step_base",
       [](json& j) { j["simulator"]["step_base"] = -1; }},
      {"step_base past step", "simulator.step_base",
       [](json& j) { j["simulator"]["step_base"] = j["state"]["step"].get<long>() + 1; }},
      {"h zero", "simulator.h", [](json& j) { j["simulator"]["h"] = hex(0.0); }},
      {"rejected negative", "simulator.rejected", [](json& j) { j["simulator"]["rejected"] = -1; }},
      {"rhs_evaluations beyond a long", "rhs_evaluations",
       [](json& j) { j["simulator"]["rhs_evaluations"] = 18446744073709551615ull; }},
      {"energy0 infinite", "simulator.energy0", [](json& j) { j["simulator"]["energy0"] = "inf"; }},
      {"max_work negative", "simulator.max_work",
       [](json& j) { j["simulator"]["max_work"] = hex(-1.0); }},
      {"contact of joint 5", "simulator.contacts[0].joint",
       [](json& j) { j["simulator"]["contacts"][0]["joint"] = 5; }},
      {"contact joint 2^32 (wraps to 0 as an int)", "simulator.contacts[0].joint",
       [](json& j) { j["simulator"]["contacts"][0]["joint"] = 4294967296ll; }},
      {"contact side 0", "simulator.contacts[0].side",
       [](json& j) { j["simulator"]["contacts"][0]["side"] = 0; }},
      {"contact starts before t = 0", "simulator.contacts[0].t_start",
       [](json& j) { j["simulator"]["contacts"][0]["t_start"] = hex(-1.0); }},
      {"contact ends after t", "simulator.contacts[0].t_end",
       [](json& j) {
         j["simulator"]["contacts"][0]["t_end"] = hex(unhex(j["state"]["t"]) + 0.01);
       }},
      {"peak force NaN", "simulator.contacts[0].peak_force",
       [](json& j) { j["simulator"]["contacts"][0]["peak_force"] = "nan"; }},
      {"peak penetration negative", "simulator.contacts[0].peak_penetration",
       [](json& j) { j["simulator"]["contacts"][0]["peak_penetration"] = hex(-1e-6); }},
      {"peak time after t", "simulator.contacts[0].t_peak",
       [](json& j) {
         j["simulator"]["contacts"][0]["t_peak"] = hex(unhex(j["state"]["t"]) + 0.01);
       }},
      {"peak time before the start", "simulator.contacts[0].t_peak",
       [](json& j) {
         json& k = j["simulator"]["contacts"][0];
         k["t_peak"] = hex(0.5 * unhex(k["t_start"]));
       }},
      {"impulse NaN", "simulator.contacts[0].impulse",
       [](json& j) { j["simulator"]["contacts"][0]["impulse"] = "nan"; }},
      {"impulse missing", "simulator.contacts[0].impulse",
       [](json& j) { j["simulator"]["contacts"][0].erase("impulse"); }},
      {"base step after the state's next", "simulator.contacts[0].step",
       [](json& j) { j["simulator"]["contacts"][0]["step"] = j["state"]["step"].get<long>() + 2; }},
      {"base step a float", "simulator.contacts[0].step",
       [](json& j) { j["simulator"]["contacts"][0]["step"] = 3.5; }},
      {"omega infinite", "simulator.contacts[0].omega",
       [](json& j) { j["simulator"]["contacts"][0]["omega"] = "inf"; }},
      {"version 1 (no contact depths)", "version", [](json& j) { j["version"] = 1; }},
      {"open contact not named open", "simulator.open[0]",
       [](json& j) { j["simulator"]["open"][0] = -1; }},
      {"open index past the contacts", "simulator.open[0]",
       [](json& j) { j["simulator"]["open"][0] = 5; }},
      {"open of no joint", "simulator.open",
       [](json& j) { j["simulator"]["open"] = json::array(); }},
      {"energy stride 0", "energy_history.stride",
       [](json& j) { j["energy_history"]["stride"] = 0; }},
      {"energy scale NaN", "energy_history.scale",
       [](json& j) { j["energy_history"]["scale"] = "nan"; }},
      {"energy beyond a float", "energy_history.energy[0]",
       [](json& j) { j["energy_history"]["energy"][0] = 1e300; }},
      {"energy steps one short", "energy_history.steps",
       [](json& j) { j["energy_history"]["steps"].erase(0); }},
      {"energy step after the state", "energy_history.steps",
       [](json& j) {
         json& st = j["energy_history"]["steps"];
         st[st.size() - 1] = j["state"]["step"].get<long>() + 1;
       }},
  };
  InspectSession target(test::scenepath("translational_joint.toml"), {}, nullptr);
  expectEachRefused(target, good, table);
}

// Generalized-alpha's memory (version 3): its algorithmic acceleration has one entry per
// coordinate (or none) and belongs to a state at or before t; its Newton counts are counts;
// its steps are on the constant grid as RK4's.
TEST(CheckpointLoad, AGeneralizedAlphaMemoryOfAnotherRunIsRefusedByName) {
  const std::vector<std::string> sets = {"solver.integrator=generalized_alpha"};
  InspectSession s(test::scenepath("flying_spaghetti.toml"), sets, nullptr);
  s.step(5);
  const std::string saved = tempFile("alpha.json");
  s.save(saved);
  const json good = readJson(saved);
  fs::remove(saved);
  ASSERT_EQ(good["version"].get<int>(), 3);
  ASSERT_EQ(good["simulator"]["alpha_acc"].size(), static_cast<std::size_t>(s.dynamics().size()));
  const double dt = s.simulator().dt();
  InspectSession target(test::scenepath("flying_spaghetti.toml"), sets, nullptr);
  expectEachRefused(
      target, good,
      {{"alpha_acc one short", "simulator.alpha_acc",
        [](json& j) { j["simulator"]["alpha_acc"].erase(0); }},
       {"alpha_acc NaN", "simulator.alpha_acc[3]",
        [](json& j) { j["simulator"]["alpha_acc"][3] = "nan"; }},
       {"alpha_acc not an array", "simulator.alpha_acc",
        [](json& j) { j["simulator"]["alpha_acc"] = hex(1.0); }},
       {"alpha_t after t", "simulator.alpha_t",
        [](json& j) { j["simulator"]["alpha_t"] = hex(unhex(j["state"]["t"]) + 1.0); }},
       {"alpha_t missing", "alpha_t", [](json& j) { j["simulator"].erase("alpha_t"); }},
       {"alpha_tangent_q one short", "simulator.alpha_tangent_q",
        [](json& j) { j["simulator"]["alpha_tangent_q"].erase(0); }},
       {"alpha_tangent_h zero", "simulator.alpha_tangent_h",
        [](json& j) { j["simulator"]["alpha_tangent_h"] = hex(0.0); }},
       {"newton iterations negative", "simulator.newton.iterations",
        [](json& j) { j["simulator"]["newton"]["iterations"] = -1; }},
       {"newton halvings negative", "simulator.newton.halvings",
        [](json& j) { j["simulator"]["newton"]["halvings"] = -1; }},
       {"newton factorizations missing", "simulator.newton.factorizations",
        [](json& j) { j["simulator"]["newton"].erase("factorizations"); }},
       {"t off the step grid", "state.t",
        [dt](json& j) { j["state"]["t"] = hex(unhex(j["state"]["t"]) + 0.5 * dt); }},
       {"version 4", "version", [](json& j) { j["version"] = 4; }}});
  // No acceleration yet (a checkpoint before the first implicit step) is one of a run.
  json none = good;
  none["simulator"]["alpha_acc"] = json::array();
  const std::string file = tempFile("none.json");
  writeJson(file, none);
  EXPECT_NO_THROW(target.load(file));
  fs::remove(file);
}

// A version 2 checkpoint (written before generalized-alpha: no alpha_acc, alpha_t, newton)
// still loads, and continues as the version 3 one of the same state.
TEST(CheckpointLoad, AVersionTwoCheckpointStillLoads) {
  InspectSession s(test::scenepath("flying_spaghetti.toml"), {}, nullptr);
  s.step(5);
  const std::string saved = tempFile("v3.json");
  s.save(saved);
  json old = readJson(saved);
  old["version"] = 2;
  for (const char* key : {"alpha_acc", "alpha_t", "alpha_tangent_q", "alpha_tangent_h", "newton"})
    old["simulator"].erase(key);
  const std::string file = tempFile("v2.json");
  writeJson(file, old);
  InspectSession a(test::scenepath("flying_spaghetti.toml"), {}, nullptr);
  InspectSession b(test::scenepath("flying_spaghetti.toml"), {}, nullptr);
  ASSERT_NO_THROW(a.load(file));
  b.load(saved);
  a.step(3);
  b.step(3);
  EXPECT_EQ(std::memcmp(a.state().q.data(), b.state().q.data(),
                        sizeof(double) * static_cast<std::size_t>(a.state().q.size())),
            0);
  fs::remove(saved);
  fs::remove(file);
}

// A joint without an end stop holds only on its rail: a slider beyond the rail's end is refused.
TEST(CheckpointLoad, ASliderOffARailWithoutStopsIsRefused) {
  const std::vector<std::string> sets = {"joint.B.end_stop.enabled=false"};
  InspectSession s(test::scenepath("translational_joint.toml"), sets, nullptr);
  ASSERT_FALSE(s.model().joints[0].stop);
  s.until(0.5);
  const std::string saved = tempFile("nostop.json");
  s.save(saved);
  const json good = readJson(saved);
  fs::remove(saved);
  const int xi = s.model().joints[0].xi;
  const std::string field = "state.q[" + std::to_string(xi) + "]";
  InspectSession target(test::scenepath("translational_joint.toml"), sets, nullptr);
  expectEachRefused(
      target, good,
      {{"xi 1024", field.c_str(), [xi](json& j) { j["state"]["q"][xi] = hex(1024.0); }},
       {"xi before the rail", field.c_str(), [xi](json& j) { j["state"]["q"][xi] = hex(-30.0); }}});
}

}  // namespace
}  // namespace efgsim

// `load /dev/zero` read without end and a FIFO with no writer would block the session (the
// inspect fuzzer's dictionary holds the first): only a regular file is read, and at most 256 MiB.
TEST(CheckpointLoad, ADeviceOrFifoIsRefusedWithoutBeingRead) {
  using efgsim::CheckpointError;
  using efgsim::readCheckpoint;
  try {
    readCheckpoint("/dev/zero");
    FAIL() << "/dev/zero was read as a checkpoint";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  const auto fifo = std::filesystem::temp_directory_path() /
                    ("efgsim-checkpoint-fifo-" + std::to_string(::getpid()));
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_THROW(readCheckpoint(fifo), CheckpointError);
  std::filesystem::remove(fifo);
}
