#pragma once
// Ctrl-C (SIGINT) and SIGTERM for the whole command, and SIGXFSZ: every signal handler of
// efgsim is installed here.
//
// Outside a DeferInterrupts scope no output has been started, so nothing is at stake: the
// handler says so and exits 130 at once (a long model build or static solve need not be waited
// for). Inside one (a run or render that is writing its outputs) the handler only counts; the
// loops stop at their next safe point, finish their files with what is complete and return
// 130, so that no file is left half written under its final name.
//
// SIGXFSZ is ignored: past a file-size limit (ulimit -f) write() then fails with EFBIG and the
// writers report it, instead of the process being killed with a half-written file.

#include <csignal>

#include "tools/common/exit_status.hpp"

namespace efgsim {

void installInterruptHandlers();
bool interrupted();     // a signal arrived inside a DeferInterrupts scope (and was not cleared)
void clearInterrupt();  // forget it (the renderer: a second Ctrl-C also stops the drawing)

class DeferInterrupts {
 public:
  DeferInterrupts();
  ~DeferInterrupts();
  DeferInterrupts(const DeferInterrupts&) = delete;
  DeferInterrupts& operator=(const DeferInterrupts&) = delete;
};

// While a StopOnInterrupt is alive, SIGINT (and SIGTERM with IntAndTerm) only set the stop flag:
// inspect stops the running command, not the session; study stops starting cases and ends the
// running ones. Installed without SA_RESTART, so that a read at inspect's prompt or study's
// waitpid returns EINTR. The previous handlers come back when it ends.
class StopOnInterrupt {
 public:
  enum class Signals { Int, IntAndTerm };
  explicit StopOnInterrupt(Signals which);
  ~StopOnInterrupt();
  StopOnInterrupt(const StopOnInterrupt&) = delete;
  StopOnInterrupt& operator=(const StopOnInterrupt&) = delete;

 private:
  struct sigaction oldInt_ {
  }, oldTerm_{};
  bool term_;
};

const volatile std::sig_atomic_t* stopFlag();  // what the inspect session polls
bool stopRequested();
void clearStop();

}  // namespace efgsim
