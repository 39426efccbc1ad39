#pragma once
// --set PATH=VALUE: overrides one scene value before the scene is read.
#include <string>
#include <toml++/toml.h>

#include "tools/scene/toml_reader.hpp"

namespace efgsim {

// Applies one override to the parsed scene. VALUE is read as a TOML value (number, boolean,
// array, quoted string) and otherwise taken as a bare string. Records the normalised key path
// in ctx.overrides. Throws SceneError naming the --set for paths that cannot exist.
void applyOverride(toml::table& root, const std::string& assignment, SourceContext& ctx);

// The name under which an array-of-tables entry is addressed: its `name`, else its index.
std::string entryName(const toml::table& entry, std::size_t index);

}  // namespace efgsim
