#pragma once
// Starts a program (no shell) with its standard output and error going to a log file, for the
// study's cases and its gnuplot charts.
#include <string>
#include <sys/types.h>
#include <vector>

namespace efgsim {

// args are the arguments after argv[0] = exe. Returns the pid, or -1 with the error code in
// `error`.
pid_t spawnLogged(const std::string& exe, std::vector<std::string> args, const std::string& log,
                  int& error);

// The whole text of a (log) file, without trailing newlines; empty if unreadable.
std::string readLog(const std::string& file);

}  // namespace efgsim
