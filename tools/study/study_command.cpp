#include "tools/study/study_command.hpp"

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <optional>
#include <cstring>
#include <fcntl.h>
#include <spawn.h>
#include <sstream>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tools/common/exit_status.hpp"
#include "tools/common/input_error.hpp"
#include "tools/common/interrupt.hpp"
#include "tools/common/output_files.hpp"
#include "tools/scene/scene_loader.hpp"
#include "tools/scene/set_override.hpp"
#include "tools/study/case_run.hpp"
#include "tools/study/closed_form.hpp"
#include "tools/study/spawn_logged.hpp"
#include "tools/study/study_pivot.hpp"
#include "tools/study/study_plan.hpp"
#include "tools/study/study_report.hpp"
#include "tools/common/messages.hpp"

namespace efgsim {
namespace fs = std::filesystem;
namespace {

StudyPlan makePlan(const StudyOptions& o) {
  if (o.scene.empty()) throw InputError("study", "", "a scene file is needed (or --collect DIR)");
  if (o.vary.empty()) throw InputError("study", "", "at least one --vary PATH=V1,V2,...");
  if (o.metrics.empty()) throw InputError("study", "", "at least one --metric");
  StudyPlan p;
  p.scene = fs::absolute(o.scene).lexically_normal().string();
  p.sets = o.sets;
  for (const auto& v : o.vary) p.vary.push_back(StudyPlan::parseVary(v));
  for (const auto& m : o.metrics) {
    Metric::parse(m);
    p.metrics.push_back(m);
  }
  if (!o.reference.empty()) p.reference = o.reference;
  p.check();  // also the number of cases
  return p;
}

// The scene keys a --vary sets (by entry name and by index): two --vary that address one key
// differently (beam.0.EI, beam.cantilever.EI) would leave the first without effect.
std::vector<std::string> keysOf(const toml::table& scene, const StudyPlan& p, const Variation& v) {
  toml::table root = scene;
  SourceContext ctx;
  for (const auto& s : p.sets) applyOverride(root, s, ctx);
  const std::string where = "--set " + v.path + "=" + v.values.front();
  applyOverride(root, v.path + "=" + v.values.front(), ctx);
  const auto depth = std::count(v.path.begin(), v.path.end(), '.');
  std::vector<std::string> keys;
  for (const auto& [key, by] : ctx.overrides)
    if (by == where && std::count(key.begin(), key.end(), '.') == depth) keys.push_back(key);
  return keys;
}

void checkDistinctKeys(const std::string& text, const StudyPlan& p) {
  const toml::table scene = toml::parse(text, std::string_view(p.scene));
  std::vector<std::vector<std::string>> keys;
  for (std::size_t i = 0; i < p.vary.size(); ++i) {
    keys.push_back(keysOf(scene, p, p.vary[i]));
    for (std::size_t j = 0; j < i; ++j)
      for (const auto& k : keys[i])
        if (std::find(keys[j].begin(), keys[j].end(), k) != keys[j].end())
          throw InputError("--vary " + p.vary[i].path, k,
                           fmt::format("the same scene key as --vary {}: vary each setting once",
                                       p.vary[j].path));
  }
}

// Every case's scene must parse and build a Model (the engine's check of the physical data,
// e.g. EI > 0): a bad --vary value is found before anything runs.
void validate(const StudyPlan& p) {
  const std::string text = readSceneText(p.scene);
  for (long k = 0; k < p.caseCount(); ++k) {
    try {
      buildModel(parseScene(text, p.scene, p.caseSets(k)));
    } catch (const SceneError& e) {
      throw SceneError(fmt::format("case {} ({})", k, fmt::join(p.caseSets(k), " ")), "", e.what());
    }
  }
  checkDistinctKeys(text, p);  // the text parsed above, so toml++ may read it
}

std::string self() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("efgsim") : p.string();
}

void writePlan(const StudyPlan& p, const fs::path& dir) {
  prepareOutputDir(dir);
  const fs::path file = dir / "study.json";
  if (fs::is_regular_file(file)) {  // not a FIFO: reading it would block (StagedOutput refuses it)
    std::ifstream in(file);
    nlohmann::json old;
    try {
      old = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception&) {
    }
    if (old != p.toJson())
      throw OutputError(
          dir.string() +
          " holds another study (study.json differs); choose another -o or remove it");
  }
  StagedOutput out(dir);
  out.add("study.json", p.toJson().dump(2) + "\n");
  out.commit();
}

int runOne(const StudyPlan& p, long k, const fs::path& dir) {
  if (k < 0 || k >= p.caseCount())
    throw InputError(fmt::format("--only {}", k), "",
                     fmt::format("the study has cases 0..{}", p.caseCount() - 1));
  const Scene scene = loadScene(p.scene, p.caseSets(k));
  std::vector<Metric> metrics;
  for (const auto& m : p.metrics) metrics.push_back(Metric::parse(m));
  const CaseResult r = runCase(scene, metrics);
  const fs::path cd = caseDir(dir.string(), k);
  prepareOutputDir(cd);
  nlohmann::json j = toJson(r);
  j["case"] = k;
  j["sets"] = p.caseSets(k);
  StagedOutput out(cd);
  out.add("case.json", j.dump(2) + "\n");
  out.commit();
  fmt::print("case {} ({}): {}, {:.3g} s\n", k, fmt::join(p.caseValues(k), ", "),
             r.ok ? "ok" : "solver failed: " + r.message, r.wallBuild + r.wallRun);
  return 0;
}

pid_t spawnCase(const std::string& exe, const StudyPlan& p, long k, const fs::path& dir) {
  const fs::path cd = caseDir(dir.string(), k);
  fs::create_directories(cd);
  int rc = 0;
  const pid_t pid = spawnLogged(exe, p.caseArgs(k, dir.string()), (cd / "log.txt").string(), rc);
  if (rc != 0) throw OutputError(fmt::format("cannot start case {}: {}", k, std::strerror(rc)));
  return pid;
}

// A case's log for a message, or what stands for it when it is empty: a case's messages go to
// its log.txt, and on a full disk they are lost (the case still exits with its status), which
// the free space of the case's directory tells.
std::string caseLog(const std::string& log, const fs::path& cd) {
  if (!log.empty()) return log;
  struct statvfs v {};
  if (::statvfs(cd.c_str(), &v) == 0 && v.f_blocks > 0 && v.f_bavail * v.f_frsize < 4096)
    return fmt::format(
        "its log.txt is empty, and its file system is full ({}: {} bytes free in {}), which may "
        "be why: the case's messages could not be written",
        std::strerror(ENOSPC), v.f_bavail * v.f_frsize, cd.string());
  return "its log.txt is empty";
}

}  // namespace

int runStudy(const StudyOptions& o) {
  if (!o.collect.empty())
    return collectStudy({o.collect, o.reference, o.plots, o.pivot, o.pivotCells});
  if (o.out.empty()) throw InputError("study", "", "-o DIR is needed");
  const StudyPlan p = makePlan(o);
  std::vector<Metric> parsed;  // by makePlan
  for (const auto& m : p.metrics) parsed.push_back(Metric::parse(m));
  const Pivot pivot = parsePivot(o.pivot, o.pivotCells, p, parsed);  // refused before anything runs
  const fs::path dir = fs::absolute(o.out).lexically_normal();
  if (o.only != StudyOptions::kNoCase) return runOne(p, o.only, dir);
  validate(p);
  if (p.reference == "closed") {  // refused before the cases run, not after
    std::vector<Metric> metrics;
    for (const auto& m : p.metrics) metrics.push_back(Metric::parse(m));
    if (const ClosedReference c = closedReference(p, metrics); !c.applies()) throw closedRefused(c);
  }
  if (!(o.jobs >= 1 && o.jobs <= 256)) throw InputError("--jobs", "", "must be 1 to 256");
  if (!o.plan && o.plots && findGnuplot().empty())
    throw OutputError("gnuplot is not on PATH (apt-get install gnuplot-nox), or use --no-plots");
  writePlan(p, dir);
  const std::string exe = self();
  const long n = p.caseCount();
  if (o.plan) {
    for (long k = 0; k < n; ++k) fmt::print("{}\n", p.caseCommand(k, exe, dir.string()));
    printError("efgsim study: {} commands; when they have run: {} study --collect {}{}\n", n, exe,
               dir.string(), pivotArguments(pivot));
    return 0;
  }
  std::optional<StopOnInterrupt> stop;  // until the cases have ended: then Ctrl-C exits again
  stop.emplace(StopOnInterrupt::Signals::IntAndTerm);
  clearStop();
  std::map<pid_t, long> running;
  long next = 0, done = 0;
  int failure = 0;
  std::string failureText;
  fmt::print("efgsim study: {} cases, {} at a time -> {}\n", n, o.jobs, dir.string());
  while ((next < n && !failure && !stopRequested()) || !running.empty()) {
    while (next < n && !failure && !stopRequested() && static_cast<int>(running.size()) < o.jobs) {
      running[spawnCase(exe, p, next, dir)] = next;
      ++next;
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) {
        if (stopRequested())
          for (const auto& [c, k] : running) ::kill(c, SIGTERM);
        continue;
      }
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const long k = it->second;
    running.erase(it);
    ++done;
    const fs::path cd = caseDir(dir.string(), k);
    const std::string log = readLog((cd / "log.txt").string());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (code == 0) {
      const std::string last =
          log.substr(log.rfind('\n') == std::string::npos ? 0 : log.rfind('\n') + 1);
      fmt::print("[{}/{}] {}\n", done, n, last.empty() ? fmt::format("case {}: ok", k) : last);
    } else if (!failure && !stopRequested()) {
      failure = code == 2 ? 2 : 1;
      failureText = fmt::format("case {} ({}) failed with status {}:\n{}", k,
                                fmt::join(p.caseValues(k), ", "), code, caseLog(log, cd));
      for (const auto& [c, kk] : running) ::kill(c, SIGTERM);
    }
  }
  stop.reset();
  if (stopRequested()) {
    printError(
        "efgsim study: interrupted; the finished cases are in {}/cases (efgsim study --collect "
        "needs all of them)\n",
        dir.string());
    return kExitInterrupted;
  }
  if (failure) {
    printError("efgsim study: {}\n", failureText);
    return failure;
  }
  return collectStudy({dir.string(), "", o.plots, o.pivot, o.pivotCells});
}

}  // namespace efgsim
