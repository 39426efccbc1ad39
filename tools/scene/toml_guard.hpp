#pragma once
// A check before toml++ sees the text. toml++ 3.3 (Debian 12) has undefined behaviour when it
// asks whether a non-ASCII character is whitespace: for most of U+00A1..U+0499 (é, ü, ...) and
// other ranges its generated table reaches __builtin_unreachable(). It asks outside strings
// and comments, and after a backslash in a multi-line string. TOML allows non-ASCII characters
// only inside strings and comments, so such a character elsewhere is a syntax error anyway:
// it is refused here, with its position, before toml++ reads it (found by the fuzzer,
// docs/reliability.md).
#include <optional>
#include <string_view>

namespace efgsim {

struct TextPosition {
  int line = 1, column = 1;  // 1-based; columns count characters (UTF-8 code points)
};

// The first non-ASCII character outside a string or a comment (or right after a backslash
// inside a multi-line basic string), if any. A leading UTF-8 byte order mark is allowed.
std::optional<TextPosition> nonAsciiOutsideStrings(std::string_view text);

}  // namespace efgsim
