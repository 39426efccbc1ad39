// The fuzz target of the inspect command language (tools/inspect/shell.hpp) against a real
// session: the joint scene (scenes/translational_joint.toml, t_end = 0.05, 50 RK4 steps), built
// once per process and returned to t = 0 (or rebuilt, after a `set` or a `load` of another
// scene) before each input, so that inputs are independent. Input: up to 16 command lines,
// executed in order. Invariants: execute never throws, returns one of the exit-status classes
// (tools/common/exit_status.hpp), and a command refused as bad input or as an output error
// leaves the state (stateJson) as it was. Files that `snap` and `save` name are written into a
// private temporary directory (the process's current directory) and removed after each input.
// A stepping command is stopped after kMaxSteps steps through the session's interrupt flag,
// and a `set` whose scene would be large (fuzz_util.hpp) is not run: cost, not bugs.
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.hpp"
#include "tools/common/exit_status.hpp"
#include "tools/inspect/session.hpp"
#include "tools/inspect/shell.hpp"
#include "tools/inspect/state_report.hpp"

namespace {

using efgsim::fuzz::check;

constexpr long kMaxSteps = 400;
constexpr std::size_t kMaxLines = 16;
const std::vector<std::string> kSets = {"solver.t_end=0.05"};

volatile std::sig_atomic_t gStop = 0;

struct Fixture {
  std::string sceneFile = EFGSIM_SOURCE_DIR "/scenes/translational_joint.toml";
  std::string sceneText = efgsim::readSceneText(sceneFile);
  std::unique_ptr<efgsim::InspectSession> session;
  std::unique_ptr<efgsim::InspectShell> shell;
  long steps = 0;  // of the command running

  void build() {
    shell.reset();
    session = std::make_unique<efgsim::InspectSession>(sceneFile, kSets, &gStop);
    shell = std::make_unique<efgsim::InspectShell>(*session, efgsim::render::GlBackend::Auto);
    shell->setProgress([this](const efgsim::State&) {
      if (++steps >= kMaxSteps) gStop = 1;
    });
  }
  // Back to the state every input starts from.
  void restart() {
    if (!session || shell->quit() || session->sets() != kSets || session->scene().file != sceneFile)
      build();
    else
      session->reset();
    shell->setWhere("");
  }
};

std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (const char c : line) {
    if (c == ' ' || c == '\t' || c == '\r') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else if (c != '"') {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// Whether a line would cost more than a fuzz input may: a snapshot over 512 x 512 pixels, or a
// `set` whose scene is large (parsed here as the session would; an error is the shell's to give).
bool tooCostly(const Fixture& f, const std::string& line) {
  const std::vector<std::string> w = words(line);
  if (w.empty()) return false;
  if (w[0] == "snap") {
    for (std::size_t i = 1; i + 1 < w.size(); ++i) {
      int width = 0, height = 0;
      if (w[i] == "--size" && std::sscanf(w[i + 1].c_str(), "%dx%d", &width, &height) == 2 &&
          static_cast<long>(width) * height > 512L * 512L)
        return true;
    }
    return false;
  }
  if (w[0] != "set" || w.size() < 2) return false;
  std::string rest = line.substr(line.find("set") + 3);
  rest.erase(0, rest.find_first_not_of(" \t"));
  const auto space = rest.find_first_of(" \t");
  const auto eq = rest.find('=');
  std::string assignment = rest;
  if (space != std::string::npos && (eq == std::string::npos || space < eq)) {
    const auto value = rest.find_first_not_of(" \t", space);  // none: `set KEY ` with no value
    assignment =
        rest.substr(0, space) + "=" + (value == std::string::npos ? "" : rest.substr(value));
  }
  std::vector<std::string> sets = f.session->sets();
  sets.push_back(assignment);
  try {
    return !efgsim::fuzz::small(efgsim::parseScene(f.sceneText, f.sceneFile, sets));
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture f;
  const std::vector<std::string> input =
      efgsim::fuzz::lines(std::string(reinterpret_cast<const char*>(data), size));
  if (input.size() > kMaxLines) return 0;
  f.restart();
  const efgsim::fuzz::InPrivateDir cwd;
  for (const std::string& line : input) {
    if (tooCostly(f, line)) break;
    const std::string before = efgsim::stateJson(*f.session);
    f.steps = 0;
    gStop = 0;
    int status = -1;
    try {
      status = f.shell->execute(line);
    } catch (...) {
      std::abort();  // execute never throws
    }
    check(status == efgsim::kExitDone || status == efgsim::kExitOutput ||
          status == efgsim::kExitInput || status == efgsim::kExitSolver ||
          status == efgsim::kExitInterrupted);
    if (status != efgsim::kExitDone) check(!f.shell->lastError().empty() || status == 130);
    // Refused: nothing changed (a solver failure keeps the last good state, an interrupt the
    // state reached).
    if (status == efgsim::kExitInput || status == efgsim::kExitOutput)
      check(efgsim::stateJson(*f.session) == before);
    f.shell->takeOutput();
    if (f.shell->quit()) break;
  }
  gStop = 0;
  return 0;
}
