#pragma once
// Ctrl-C (SIGINT) and SIGTERM for the whole command, and SIGXFSZ.
//
// Outside a DeferInterrupts scope no output has been started, so nothing is at stake: the
// handler says so and exits 130 at once (a long model build or static solve need not be waited
// for). Inside one (a run or render that is writing its outputs) the handler only counts; the
// loops stop at their next safe point, finish their files with what is complete and return
// 130, so that no file is left half written under its final name.
//
// SIGXFSZ is ignored: past a file-size limit (ulimit -f) write() then fails with EFBIG and the
// writers report it, instead of the process being killed with a half-written file.

#include "tools/common/exit_status.hpp"

namespace efgsim {

void installInterruptHandlers();
bool interrupted();    // a signal arrived inside a DeferInterrupts scope (and was not cleared)
void clearInterrupt();  // forget it (the renderer: a second Ctrl-C also stops the drawing)

class DeferInterrupts {
public:
  DeferInterrupts();
  ~DeferInterrupts();
  DeferInterrupts(const DeferInterrupts&) = delete;
  DeferInterrupts& operator=(const DeferInterrupts&) = delete;
};

}  // namespace efgsim
