#pragma once
// An error in a scene or a --set override, located as file:line:column and key path.
#include "tools/common/input_error.hpp"

namespace efgsim {

struct SceneError : InputError {
  using InputError::InputError;
};

}  // namespace efgsim
