#include "tools/inspect/inspect_command.hpp"

#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <unistd.h>

#include "tools/inspect/session.hpp"
#include "tools/inspect/shell.hpp"
#include "tools/common/exit_status.hpp"
#include "tools/common/input_error.hpp"
#include "tools/common/interrupt.hpp"
#include "tools/common/messages.hpp"

namespace efgsim {

int runInspect(const InspectOptions& o) {
  // Ctrl-C stops a running command, not the session, and abandons the line being typed.
  StopOnInterrupt handler(StopOnInterrupt::Signals::Int);
  clearStop();
  const auto gl = render::parseGlBackend(o.gl);  // refused before the scene is read
  if (!gl) throw InputError("--gl " + o.gl, "", "expected auto, egl or osmesa");
  InspectSession session(o.scene, o.sets, stopFlag());
  InspectShell shell(session, *gl);
  std::ifstream file;
  if (!o.script.empty()) {
    std::error_code ec;
    if (std::filesystem::is_directory(o.script, ec))
      throw InputError(o.script, "", "is a directory, not a script of commands");
    file.open(o.script);
    if (!file) throw InputError(o.script, "", "cannot open the script");
  }
  std::istream& in = o.script.empty() ? std::cin : file;
  const bool interactive = o.script.empty() && ::isatty(STDIN_FILENO);
  const std::string name = o.script.empty() ? "<stdin>" : o.script;
  if (interactive) {
    const Model& m = session.model();
    fmt::print(
        "efgsim inspect {}{}: {} coordinates, dt = {:g}, t_end = {:g}\n"
        "Commands: step, advance, until (T, contact, peak, release), state, snap, set, save, "
        "load, back, reset, help, quit.\n",
        o.scene, session.scene().title.empty() ? "" : " (" + session.scene().title + ")",
        session.dynamics().size(), session.simulator().dt(), m.solver.tEnd);
  }
  std::string line;
  long lineNo = 0;
  while (!shell.quit()) {
    if (interactive) {
      fmt::print("inspect t={:.4f}> ", session.state().t);
      std::fflush(stdout);
    }
    clearStop();
    if (!std::getline(in, line)) {
      if (interactive && stopRequested()) {  // Ctrl-C at the prompt: a fresh prompt
        std::cin.clear();
        std::clearerr(stdin);
        fmt::print("\n");
        continue;
      }
      if (interactive) fmt::print("\n");
      break;
    }
    ++lineNo;
    // A UTF-8 byte order mark (editors on Windows write one) is not part of the first command.
    if (lineNo == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (o.echo) fmt::print("> {}\n", line);
    shell.setWhere(interactive ? "" : fmt::format("{}:{}: ", name, lineNo));
    const int status = shell.execute(line);
    fmt::print("{}", shell.takeOutput());
    std::fflush(stdout);
    if (status == kExitDone) continue;
    if (interactive) {
      if (status != kExitInterrupted) printError("{}\n", shell.lastError());
      continue;
    }
    if (status == kExitInterrupted) {
      printError("efgsim inspect: {}:{}: interrupted\n", name, lineNo);
      return kExitInterrupted;
    }
    printError("efgsim inspect: {}:{}: {}\n", name, lineNo, shell.lastError());
    return status;
  }
  if (in.bad())
    throw InputError(name, "", fmt::format("cannot read the script after line {}", lineNo));
  return kExitDone;
}

}  // namespace efgsim
