#include "tools/common/interrupt.hpp"

#include <atomic>
#include <csignal>
#include <unistd.h>

namespace efgsim {
namespace {

// Lock-free atomics: safe in a signal handler, and seen by the drawing and encoding threads.
std::atomic<int> gDeferred{0};
std::atomic<int> gSignals{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void onSignal(int) {
  if (gDeferred.load() == 0) {
    static const char msg[] = "efgsim: interrupted\n";
    [[maybe_unused]] const auto n = ::write(STDERR_FILENO, msg, sizeof msg - 1);
    ::_exit(kExitInterrupted);
  }
  gSignals.fetch_add(1);
}

volatile std::sig_atomic_t gStop = 0;
extern "C" void onStopSignal(int) {
  gStop = 1;
}

}  // namespace

void installInterruptHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // writes and waits resume; the loops poll interrupted()
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGXFSZ, SIG_IGN);
}

bool interrupted() {
  return gSignals.load() != 0;
}
void clearInterrupt() {
  gSignals.store(0);
}

DeferInterrupts::DeferInterrupts() {
  gDeferred.fetch_add(1);
}
DeferInterrupts::~DeferInterrupts() {
  gDeferred.fetch_sub(1);
}

StopOnInterrupt::StopOnInterrupt(Signals which) : term_(which == Signals::IntAndTerm) {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking read or waitpid returns EINTR
  sigaction(SIGINT, &sa, &oldInt_);
  if (term_) sigaction(SIGTERM, &sa, &oldTerm_);
}

StopOnInterrupt::~StopOnInterrupt() {
  sigaction(SIGINT, &oldInt_, nullptr);
  if (term_) sigaction(SIGTERM, &oldTerm_, nullptr);
}

const volatile std::sig_atomic_t* stopFlag() {
  return &gStop;
}
bool stopRequested() {
  return gStop != 0;
}
void clearStop() {
  gStop = 0;
}

}  // namespace efgsim
