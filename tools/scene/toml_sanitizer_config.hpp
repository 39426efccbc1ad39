#pragma once
// Included before toml++ in the sanitizer build only (tools/scene/CMakeLists.txt), which
// compiles toml++ from its header. toml++ 3.3's internal asserts are off here, as in Debian's
// release libtomlplusplus.so that the plain build links: one of them is a known upstream bug
// (parse_table_header calls parse_key on a character that is no key start, e.g. "[%a]";
// marzer/tomlplusplus PR #301) that aborts where the library itself goes on to report a clean
// syntax error. ASan and UBSan still instrument the parser. docs/reliability.md.
#define TOML_ASSERT(expr) static_cast<void>(0)
