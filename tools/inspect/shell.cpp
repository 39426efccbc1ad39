#include "tools/inspect/shell.hpp"

#include <cerrno>
#include <cstdio>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <iterator>
#include <utility>

#include "engine/number_text.hpp"
#include "tools/inspect/session.hpp"
#include "tools/inspect/snap.hpp"
#include "tools/inspect/state_report.hpp"
#include "tools/common/exit_status.hpp"
#include "tools/common/input_error.hpp"
#include "tools/common/output_files.hpp"
#include "tools/common/progress_bar.hpp"

namespace efgsim {
namespace {

struct Help {
  const char* name;
  const char* usage;
  const char* text;
};

const Help kHelp[] = {
    {"step", "step [N]", "Advance N time steps (default 1)."},
    {"advance", "advance DT",
     "Advance by DT of simulated time (to the first step at or after t + DT)."},
    {"until", "until T | contact | peak | release",
     "Advance to the first step at or after time T; or to the next end-stop event, stopping "
     "at its instant inside the step (RK4): contact, a new engagement begins (clearance 0); "
     "peak, an engaged slider is deepest (stop force = peak force); release, the open contact "
     "or the next one ends. dopri5 and generalized_alpha locate no events: they stop at the end "
     "of the step in which it happened, and refuse peak."},
    {"state", "state [--json]",
     "Print t, step, energies, drift, each joint's xi, residual, stop force and contact (free, "
     "engaged, or engaging / releasing at a contact's first / last instant), the beam ends and "
     "recent contacts with their peak force, depth and impulse; --json prints one line of JSON "
     "in round-trip precision."},
    {"snap", "snap FILE.png [--size WxH]",
     "Write the current frame with the overlay panel (state table, energy history, the command) "
     "as a PNG (default 1280x720)."},
    {"set", "set PATH VALUE",
     "Change a scene value (as --set PATH=VALUE, e.g. set load.torque.moment 70) and go on from "
     "the current state. Changes of geometry, nodes, support radius, supports or joints restart "
     "at t = 0; everything else keeps the state."},
    {"save", "save FILE",
     "Write a checkpoint (scene, overrides, state, contacts) that load restores bit for bit."},
    {"load", "load FILE", "Restore a checkpoint (rebuilding its own scene if it differs)."},
    {"back", "back [N]", "Return to the state N steps back (default 1) from the recent history."},
    {"reset", "reset", "Return to t = 0 with the current scene values."},
    {"help", "help [COMMAND]", "List the commands, or explain one."},
    {"quit", "quit", "Leave the session (also: exit, end of input, Ctrl-D)."},
};

std::vector<std::string> tokenize(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false, any = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
      any = true;
    } else if (!quoted && (c == ' ' || c == '\t' || c == '\r')) {
      if (any) out.push_back(cur);
      cur.clear();
      any = false;
    } else {
      cur += c;
      any = true;
    }
  }
  if (quoted) throw CommandError("unbalanced quote");
  if (any) out.push_back(cur);
  return out;
}

double number(const std::string& cmd, const std::string& token) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(token.c_str(), &end);
  if (token.empty() || end != token.c_str() + token.size() || errno == ERANGE || !std::isfinite(x))
    throw CommandError(fmt::format("{}: '{}' is not a finite number", cmd, token));
  return x;
}

long count(const std::string& cmd, const std::string& token) {
  const double x = number(cmd, token);
  if (x != std::floor(x) || x < 1 || x > 1e12)
    throw CommandError(fmt::format("{}: '{}' is not a count of at least 1", cmd, token));
  return static_cast<long>(x);
}

// The name of a file to write: an option-looking word (`snap --size`) is a usage error, not a
// file named "--size" (./-x.png names such a file).
const std::string& outputName(const std::string& cmd, const std::string& token) {
  if (token.size() > 1 && token[0] == '-')
    throw CommandError(fmt::format("{}: '{}' looks like an option, not a file name", cmd, token));
  return token;
}

}  // namespace

class InspectShell::Impl {
 public:
  Impl(InspectSession& s, render::GlBackend gl) : s_(s), snap_(gl) {}
  bool quit = false;
  std::string where;  // "script.txt:3: " in scripts, for the caption
  std::string out;    // what the commands printed, for the caller
  std::function<void(const State&)> progress;

  // Runs one command line; returns an exit-status class (kExitDone if fine).
  int execute(const std::string& line) {
    // No command takes a control byte (a NUL cut the messages short, an escape sequence would
    // act on the terminal): refused, with the whole line shown (tabs separate, a CR ends a line).
    for (const char c : line) {
      const auto u = static_cast<unsigned char>(c);
      if ((u < 0x20 && c != '\t' && c != '\r') || u == 0x7f)
        return complain(kExitInput, fmt::format("the line '{}' holds a control byte (\\x{:02x})",
                                                printable(line), u));
    }
    std::vector<std::string> tok;
    try {
      tok = tokenize(line);
    } catch (const CommandError& e) {
      return complain(kExitInput, e.what());
    }
    if (tok.empty() || tok[0][0] == '#') return kExitDone;
    const std::string& cmd = tok[0];
    try {
      return dispatch(cmd, tok, line);
    } catch (const CommandError& e) {
      return complain(kExitInput, e.what());
    } catch (const InputError& e) {
      return complain(kExitInput, fmt::format("{}: {}", cmd, e.what()));
    } catch (const CheckpointError& e) {
      return complain(kExitInput, fmt::format("{}: {}", cmd, e.what()));
    } catch (const OutputError& e) {
      return complain(kExitOutput, fmt::format("{}: {}", cmd, e.what()));
    } catch (const render::RenderError& e) {
      return complain(kExitOutput, fmt::format("{}: {}", cmd, e.what()));
    } catch (const std::bad_alloc&) {
      return complain(kExitOutput, fmt::format("{}: out of memory", cmd));
    } catch (const std::exception& e) {
      // Not expected: say so, keep the session (the state is that before the command).
      return complain(kExitOutput, fmt::format("{}: internal error: {}", cmd, e.what()));
    }
  }

  std::string lastError;

 private:
  int complain(int status, const std::string& msg) {
    lastError = msg;
    return status;
  }

  void arity(const std::vector<std::string>& tok, std::size_t lo, std::size_t hi) {
    const std::size_t n = tok.size() - 1;
    if (n < lo || n > hi) {
      for (const Help& h : kHelp)
        if (tok[0] == h.name) throw CommandError(fmt::format("usage: {}", h.usage));
    }
  }

  // " (did you mean 'step'?)" for a command within two edits of a known one.
  static std::string suggestion(const std::string& cmd) {
    std::string best;
    std::size_t bestDistance = 3;
    for (const Help& h : kHelp) {
      const std::string n = h.name;
      std::vector<std::size_t> d(n.size() + 1);
      for (std::size_t j = 0; j <= n.size(); ++j) d[j] = j;
      for (std::size_t i = 1; i <= cmd.size(); ++i) {
        std::size_t diag = d[0];
        d[0] = i;
        for (std::size_t j = 1; j <= n.size(); ++j) {
          const std::size_t up = d[j];
          d[j] = std::min({d[j] + 1, d[j - 1] + 1, diag + (cmd[i - 1] == n[j - 1] ? 0 : 1)});
          diag = up;
        }
      }
      if (d[n.size()] < bestDistance) bestDistance = d[n.size()], best = n;
    }
    return best.empty() ? "" : " (did you mean '" + best + "'?)";
  }

  template <class... A>
  void say(fmt::format_string<A...> f, A&&... a) {
    fmt::format_to(std::back_inserter(out), f, std::forward<A>(a)...);
  }

  // Runs a stepping command with a progress bar on a terminal (after 0.1 s), or the caller's
  // progress hook.
  template <class F>
  RunResult withProgress(F f) {
    if (progress) {
      s_.onStep(progress);
      RunResult r = f();
      s_.onStep({});
      return r;
    }
    ProgressBar bar("inspect");
    const double tEnd = s_.model().solver.tEnd;
    s_.onStep([&](const State& st) { bar.update(st.t / tEnd, fmt::format("t = {:.4f}", st.t)); });
    RunResult r = f();
    s_.onStep({});
    bar.clear();
    return r;
  }

  int report(const RunResult& r, long stepsBefore) {
    const State& st = s_.state();
    if (r.atEvent)  // paused inside a step: st.step is the last completed one
      say("t = {:.9f}, inside step {} (+{} whole steps, {:.3f} s)\n", st.t, st.step + 1,
          st.step - stepsBefore, r.wall);
    else
      say("t = {:.6f}, step {} (+{} steps, {:.3f} s)\n", st.t, st.step, st.step - stepsBefore,
          r.wall);
    if (!r.message.empty() && !r.failed) say("{}\n", r.message);
    if (r.interrupted) {
      say("interrupted\n");
      return kExitInterrupted;
    }
    if (r.failed)
      return complain(kExitSolver,
                      "the solver failed: " + r.message + " (the state is the last good one)");
    if (r.finished) say("reached t_end = {:g}\n", s_.model().solver.tEnd);
    return kExitDone;
  }

  // One command line, split: its name (tok[0]), its words and the whole line.
  struct Command {
    const std::string& cmd;
    const std::vector<std::string>& tok;
    const std::string& line;
  };
  using Handler = int (Impl::*)(const Command&);
  struct Entry {
    const char* name;
    Handler run;
  };

  // Runs a command by its handler in the table of command names; an unknown name is refused,
  // with the nearest known one.
  int dispatch(const std::string& cmd, const std::vector<std::string>& tok,
               const std::string& line) {
    static const Entry kCommands[] = {
        {"quit", &Impl::quitCommand},       {"exit", &Impl::quitCommand},
        {"help", &Impl::helpCommand},       {"step", &Impl::stepCommand},
        {"advance", &Impl::advanceCommand}, {"until", &Impl::untilCommand},
        {"state", &Impl::stateCommand},     {"snap", &Impl::snapCommand},
        {"set", &Impl::setCommand},         {"save", &Impl::saveCommand},
        {"load", &Impl::loadCommand},       {"back", &Impl::backCommand},
        {"reset", &Impl::resetCommand},
    };
    const Command c{cmd, tok, line};
    for (const Entry& e : kCommands)
      if (cmd == e.name) return (this->*e.run)(c);
    throw CommandError(
        fmt::format("unknown command '{}'{} (help lists the commands)", cmd, suggestion(cmd)));
  }

  // quit, exit: ends the session.
  int quitCommand(const Command& c) {
    arity(c.tok, 0, 0);
    quit = true;
    return kExitDone;
  }

  // help [COMMAND]: the list of commands, or one command's usage and text.
  int helpCommand(const Command& c) {
    const std::vector<std::string>& tok = c.tok;
    arity(tok, 0, 1);
    for (const Help& h : kHelp)
      if (tok.size() == 1)
        say("  {:<28} {}\n", h.usage, h.text);
      else if (tok[1] == h.name)
        return say("{}\n  {}\n", h.usage, h.text), kExitDone;
    if (tok.size() == 2) throw CommandError(fmt::format("help: no command '{}'", tok[1]));
    return kExitDone;
  }

  // step [N]: N time steps.
  int stepCommand(const Command& c) {
    const long before = s_.state().step;
    arity(c.tok, 0, 1);
    const long n = c.tok.size() > 1 ? count(c.cmd, c.tok[1]) : 1;
    finishedGuard(c.cmd);
    return changed(c.line, report(withProgress([&] { return s_.step(n); }), before));
  }

  // advance DT: to the first step at or after t + DT.
  int advanceCommand(const Command& c) {
    const long before = s_.state().step;
    arity(c.tok, 1, 1);
    const double dt = number(c.cmd, c.tok[1]);
    if (!(dt > 0.0)) throw CommandError("advance: DT must be positive");
    finishedGuard(c.cmd);
    return changed(c.line,
                   report(withProgress([&] { return s_.until(s_.state().t + dt); }), before));
  }

  // until T | contact | peak | release: to the first step at or after T (after now, within
  // t_end), or to the next end-stop event of that kind.
  int untilCommand(const Command& c) {
    const long before = s_.state().step;
    arity(c.tok, 1, 1);
    finishedGuard(c.cmd);
    using Run = RunResult (InspectSession::*)();
    const std::pair<const char*, Run> events[] = {{"contact", &InspectSession::untilContact},
                                                  {"peak", &InspectSession::untilPeak},
                                                  {"release", &InspectSession::untilRelease}};
    for (const auto& event : events)  // (clang 14 cannot capture a structured binding)
      if (c.tok[1] == event.first) {
        const Run run = event.second;
        return changed(c.line, report(withProgress([&] { return (s_.*run)(); }), before));
      }
    double t = 0.0;
    try {
      t = number(c.cmd, c.tok[1]);
    } catch (const CommandError&) {
      throw CommandError(fmt::format("until: '{}' is neither a time T nor contact, peak or release",
                                     printable(c.tok[1])));
    }
    const double tEnd = s_.model().solver.tEnd;
    if (t > tEnd)
      throw CommandError(
          fmt::format("until: T = {} lies beyond t_end = {} (set solver.t_end to run longer)",
                      roundTrip(t), roundTrip(tEnd)));
    if (t <= s_.state().t)
      throw CommandError(fmt::format(
          "until: T = {} is not after the current t = {} (use back, reset or load to go back)",
          roundTrip(t), roundTrip(s_.state().t)));
    return changed(c.line, report(withProgress([&] { return s_.until(t); }), before));
  }

  // state [--json]: the state as a table, or as one line of JSON.
  int stateCommand(const Command& c) {
    arity(c.tok, 0, 1);
    if (c.tok.size() == 2 && c.tok[1] != "--json") throw CommandError("usage: state [--json]");
    say("{}", c.tok.size() == 2 ? stateJson(s_) + "\n" : stateTable(s_));
    return kExitDone;
  }

  // snap FILE.png [--size WxH]: the current frame with the overlay panel and a caption saying
  // where the state came from.
  int snapCommand(const Command& c) {
    const std::vector<std::string>& tok = c.tok;
    int w = 1280, h = 720;
    if (tok.size() == 4 && tok[2] == "--size") {
      char x = 0;
      int n = 0;
      if (std::sscanf(tok[3].c_str(), "%d%c%d%n", &w, &x, &h, &n) != 3 || x != 'x' ||
          n != static_cast<int>(tok[3].size()) || w < 16 || h < 16 || w > 8192 || h > 8192)
        throw CommandError(fmt::format("snap: --size '{}': expected WxH, 16 to 8192 each", tok[3]));
    } else if (tok.size() != 2) {
      throw CommandError("usage: snap FILE.png [--size WxH]");
    }
    outputName(c.cmd, tok[1]);
    const std::string caption =
        fmt::format("efgsim inspect {}{}\nstate from: {}\nsnapshot: {}{}", s_.scene().file,
                    s_.sets().empty() ? "" : fmt::format(" (+{} overrides)", s_.sets().size()),
                    madeBy_.empty() ? "the initial state" : madeBy_, where, c.line);
    snap_.snap(s_, tok[1], w, h, caption);
    say("wrote {} ({}x{}, t = {:.6f})\n", tok[1], w, h, s_.state().t);
    return kExitDone;
  }

  // set PATH VALUE (VALUE is the rest of the line, e.g. an array), or set PATH=VALUE.
  int setCommand(const Command& c) {
    const std::string& line = c.line;
    std::string rest = line.substr(line.find("set") + 3);
    rest.erase(0, rest.find_first_not_of(" \t"));
    std::string path, value;
    const auto space = rest.find_first_of(" \t");
    const auto eq = rest.find('=');
    if (eq != std::string::npos && (space == std::string::npos || eq < space)) {
      path = rest.substr(0, eq);
      value = rest.substr(eq + 1);
    } else if (space != std::string::npos) {
      path = rest.substr(0, space);
      const auto v = rest.find_first_not_of(" \t\r", space);
      if (v != std::string::npos) value = rest.substr(v);
    }
    while (!value.empty() && (value.back() == ' ' || value.back() == '\t' || value.back() == '\r'))
      value.pop_back();
    if (path.empty() || value.empty()) throw CommandError("usage: set PATH VALUE");
    say("{}\n", s_.set(path, value));
    return changed(line, kExitDone);
  }

  // save FILE: a checkpoint.
  int saveCommand(const Command& c) {
    arity(c.tok, 1, 1);
    s_.save(outputName(c.cmd, c.tok[1]));
    say("saved {} (t = {:.6f}, step {})\n", c.tok[1], s_.state().t, s_.state().step);
    return kExitDone;
  }

  // load FILE: restores a checkpoint.
  int loadCommand(const Command& c) {
    arity(c.tok, 1, 1);
    say("{}\n", s_.load(c.tok[1]));
    return changed(c.line, kExitDone);
  }

  // back [N]: the state N steps back in the recent history.
  int backCommand(const Command& c) {
    arity(c.tok, 0, 1);
    const long n = s_.back(c.tok.size() > 1 ? count(c.cmd, c.tok[1]) : 1);
    say("back {}: t = {:.6f}, step {} ({} earlier states kept)\n", n, s_.state().t, s_.state().step,
        s_.historySize());
    return changed(c.line, kExitDone);
  }

  // reset: t = 0 with the current scene values.
  int resetCommand(const Command& c) {
    arity(c.tok, 0, 0);
    s_.reset();
    say("reset to t = 0\n");
    return changed(c.line, kExitDone);
  }

  void finishedGuard(const std::string& cmd) const {
    if (s_.simulator().finished(s_.state()))
      throw CommandError(
          fmt::format("{}: the run is at t_end = {} (set solver.t_end to run longer)", cmd,
                      roundTrip(s_.model().solver.tEnd)));
  }

  int changed(const std::string& line, int status) {
    madeBy_ = where + line;
    return status;
  }

  InspectSession& s_;
  SnapRenderer snap_;
  std::string madeBy_;
};

InspectShell::InspectShell(InspectSession& session, render::GlBackend gl)
    : impl_(std::make_unique<Impl>(session, gl)) {}
InspectShell::~InspectShell() = default;

int InspectShell::execute(const std::string& line) {
  return impl_->execute(line);
}

std::string InspectShell::takeOutput() {
  return std::exchange(impl_->out, {});
}

const std::string& InspectShell::lastError() const {
  return impl_->lastError;
}

bool InspectShell::quit() const {
  return impl_->quit;
}

void InspectShell::setWhere(std::string where) {
  impl_->where = std::move(where);
}

void InspectShell::setProgress(std::function<void(const State&)> f) {
  impl_->progress = std::move(f);
}

}  // namespace efgsim
