#pragma once
// Messages on stderr that cannot throw. fmt::print throws fmt::system_error when the write
// fails: stderr redirected to a file on a full disk or past a file-size limit (a study's case
// log on a full disk). In an error path that exception escapes the handler and ends the process
// with std::terminate (SIGABRT) instead of the exit status the message was for. A message that
// cannot be written is lost; the exit status still says what happened.
#include <cstdio>
#include <fmt/format.h>
#include <string>
#include <utility>

namespace efgsim {

template <class... Args>
void printError(fmt::format_string<Args...> format, Args&&... args) noexcept {
  try {  // fmt::format can throw std::bad_alloc: in main's handler of bad_alloc, say, too
    const std::string text = fmt::format(format, std::forward<Args>(args)...);
    std::fwrite(text.data(), 1, text.size(), stderr);
  } catch (...) {
    std::fputs("efgsim: a message could not be formatted (out of memory)\n", stderr);
  }
}

}  // namespace efgsim
