#pragma once
// What `state` prints: a table for people, or one line of JSON (floats in round-trip
// precision) for scripts.
#include <string>

#include "tools/inspect/session.hpp"

namespace efgsim {

std::string stateTable(const InspectSession& s);
std::string stateJson(const InspectSession& s);

}  // namespace efgsim
