#pragma once
// Bad input, located: "where: key: what is wrong". Thrown for the command line (an option and its
// value), study.json and case results, inspect scripts; SceneError (tools/scene/scene_error.hpp)
// is the kind for scene files and --set. Every command reports it and exits kExitInput.
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace efgsim {

// Text for a message: control bytes (a NUL, an escape sequence of the terminal) as \xNN, so
// that a message echoing a user's string shows all of it and nothing acts on the terminal.
inline std::string printable(std::string_view text) {
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

struct InputError : std::runtime_error {
  InputError(std::string where, std::string keyPath, std::string msg)
      : std::runtime_error(printable(where + ": " + (keyPath.empty() ? "" : keyPath + ": ") + msg)),
        location(std::move(where)),
        key(std::move(keyPath)),
        message(std::move(msg)) {}
  std::string location;  // "file:line:column", "--set PATH=VALUE" or "--fps"
  std::string key;       // key path, e.g. "beam.cantilever.discretization.support"
  std::string message;   // what is wrong
};

}  // namespace efgsim
