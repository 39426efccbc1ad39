#pragma once
// The inspect command language: one command line at a time against an InspectSession (step,
// advance, until, state, snap, set, save, load, back, reset, help, quit). Its output is kept
// for the caller (`efgsim inspect` prints it; `efgsim view` returns it to the browser), its
// errors are messages and exit-status classes (tools/common/exit_status.hpp); the session is
// unchanged by a command that fails.
#include <functional>
#include <memory>
#include <string>

#include "engine/simulator.hpp"
#include "render/gl_context.hpp"

namespace efgsim {

class InspectSession;

class InspectShell {
 public:
  // Snapshots (`snap`) are drawn with `gl`.
  InspectShell(InspectSession& session, render::GlBackend gl);
  ~InspectShell();
  InspectShell(const InspectShell&) = delete;
  InspectShell& operator=(const InspectShell&) = delete;

  // Runs one command line; kExitDone, or the class of its failure (lastError() says why).
  int execute(const std::string& line);
  // What the commands printed since the last call (lines ending in '\n').
  std::string takeOutput();
  const std::string& lastError() const;
  bool quit() const;  // `quit` or `exit` was given
  // "script.txt:3: " in scripts: where a command came from, for the snapshots' caption.
  void setWhere(std::string where);
  // Called after every step of a stepping command instead of the terminal's progress bar
  // (efgsim view draws live frames); empty: the progress bar.
  void setProgress(std::function<void(const State&)> f);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace efgsim
