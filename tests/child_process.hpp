#pragma once
// Running efgsim as a child process for the fault tests: started with its output in a file,
// signalled at a chosen event, and waited for with its exit status or terminating signal.
#include <filesystem>
#include <string>
#include <sys/types.h>
#include <vector>

namespace efgsim::test {

struct Child {
  pid_t pid = -1;
  std::filesystem::path log;  // stdout and stderr
};

struct Ended {
  bool exited = false;  // exited (status), or killed by a signal (signal)
  int status = -1;
  int signal = 0;
  std::string output;
};

// argv[0] is the program; `limitKiB` > 0 sets RLIMIT_FSIZE (ulimit -f) in the child.
Child start(const std::vector<std::string>& argv, const std::filesystem::path& log,
            long limitKiB = 0);
Ended wait(const Child& c);
// Polls (every 10 ms) until `ready()` or the child has ended; true if ready.
template <class F>
bool waitFor(const Child& c, F ready);
bool alive(const Child& c);
void pause10ms();

template <class F>
bool waitFor(const Child& c, F ready) {
  while (alive(c)) {
    if (ready()) return true;
    pause10ms();
  }
  return ready();
}

// The pid of a direct child of `parent` whose command name is `name` (from /proc), or -1.
pid_t childNamed(pid_t parent, const std::string& name);

}  // namespace efgsim::test
