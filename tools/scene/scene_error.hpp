#pragma once
// An error in a scene or a --set override, located as file:line:column and key path.
#include <stdexcept>
#include <string>

namespace efgsim {

struct SceneError : std::runtime_error {
  SceneError(std::string where, std::string keyPath, std::string msg)
      : std::runtime_error(where + ": " + (keyPath.empty() ? "" : keyPath + ": ") + msg),
        location(std::move(where)), key(std::move(keyPath)), message(std::move(msg)) {}
  std::string location;  // "file:line:column" or "--set PATH=VALUE"
  std::string key;       // key path, e.g. "beam.cantilever.discretization.support"
  std::string message;   // what is wrong
};

}  // namespace efgsim
