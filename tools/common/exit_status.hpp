#pragma once
// The exit statuses of every efgsim command (and of the programs in tools/paper, tools/bench).

namespace efgsim {

enum ExitStatus : int {
  kExitDone = 0,
  kExitOutput = 1,         // an output could not be written (efgsim compare: also "images differ")
  kExitInput = 2,          // bad input: scene, --set, command line, study.json, a script
  kExitSolver = 3,         // the solver failed; no output is written
  kExitInterrupted = 130,  // Ctrl-C or SIGTERM (128 + SIGINT)
};

}  // namespace efgsim
