#include "tests/child_process.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>
#include <fcntl.h>
#include <fstream>
#include <iterator>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace efgsim::test {
namespace fs = std::filesystem;

Child start(const std::vector<std::string>& argv, const fs::path& log, long limitKiB) {
  Child c;
  c.log = log;
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  c.pid = ::fork();
  if (c.pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    ::close(fd);
    if (limitKiB > 0) {
      const rlimit r{static_cast<rlim_t>(limitKiB) * 1024, static_cast<rlim_t>(limitKiB) * 1024};
      ::setrlimit(RLIMIT_FSIZE, &r);
    }
    ::signal(SIGINT, SIG_DFL);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  return c;
}

bool alive(const Child& c) {
  // waitid with WNOWAIT: has it ended, without reaping it.
  siginfo_t info{};
  return ::waitid(P_PID, static_cast<id_t>(c.pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
         info.si_pid == 0;
}

void pause10ms() {
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

Ended wait(const Child& c) {
  Ended e;
  int st = 0;
  ::waitpid(c.pid, &st, 0);
  e.exited = WIFEXITED(st);
  e.status = e.exited ? WEXITSTATUS(st) : -1;
  e.signal = WIFSIGNALED(st) ? WTERMSIG(st) : 0;
  std::ifstream in(c.log, std::ios::binary);
  e.output.assign(std::istreambuf_iterator<char>(in), {});
  return e;
}

pid_t childNamed(pid_t parent, const std::string& name) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    // pid (comm) state ppid ...
    const auto open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    const std::string comm = line.substr(open + 1, close - open - 1);
    char state = 0;
    int ppid = 0;
    if (std::sscanf(line.c_str() + close + 1, " %c %d", &state, &ppid) != 2) continue;
    if (ppid == parent && comm == name) return static_cast<pid_t>(std::stol(pid));
  }
  return -1;
}

}  // namespace efgsim::test
