#include "tools/scene/toml_guard.hpp"

namespace efgsim {

std::optional<TextPosition> nonAsciiOutsideStrings(std::string_view text) {
  enum class In { Code, Comment, Basic, Literal, MultiBasic, MultiLiteral } in = In::Code;
  TextPosition pos;
  std::size_t i = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  auto starts = [&](std::string_view s) { return text.substr(i, s.size()) == s; };
  // A multi-line string may end in up to five quotes: two of them content, then the three.
  auto closing = [&](char q) {
    std::size_t n = 0;
    while (n < 5 && i + n < text.size() && text[i + n] == q) ++n;
    return n;
  };
  auto advance = [&](std::size_t n) {
    for (std::size_t k = 0; k < n && i < text.size(); ++k, ++i) {
      const unsigned char c = static_cast<unsigned char>(text[i]);
      if (c == '\n') {
        ++pos.line;
        pos.column = 1;
      } else if ((c & 0xC0) != 0x80) {  // not a UTF-8 continuation byte: a new character
        ++pos.column;
      }
    }
  };
  while (i < text.size()) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    switch (in) {
      case In::Code:
        if (c >= 0x80) return pos;
        if (c == '#') in = In::Comment;
        if (c == '"') in = starts("\"\"\"") ? In::MultiBasic : In::Basic;
        if (c == '\'') in = starts("'''") ? In::MultiLiteral : In::Literal;
        advance(in == In::MultiBasic || in == In::MultiLiteral ? 3 : 1);
        continue;
      case In::Comment:
        if (c == '\n') in = In::Code;
        break;
      case In::Basic:
        if (c == '\\') {
          advance(1);
          if (i < text.size() && static_cast<unsigned char>(text[i]) >= 0x80) return pos;
          break;
        }
        if (c == '"' || c == '\n') in = In::Code;  // an unterminated string is toml++'s error
        break;
      case In::Literal:
        if (c == '\'' || c == '\n') in = In::Code;
        break;
      case In::MultiBasic:
        if (c == '\\') {  // an escape, or a line-ending backslash that trims whitespace
          advance(1);
          const auto white = [&] {
            return i < text.size() &&
                   (text[i] == ' ' || text[i] == '\t' || text[i] == '\r' || text[i] == '\n');
          };
          if (white()) {
            while (white()) advance(1);
          } else if (i < text.size() && static_cast<unsigned char>(text[i]) < 0x80) {
            advance(1);  // the escaped character, e.g. a quote
            continue;
          }
          if (i < text.size() && static_cast<unsigned char>(text[i]) >= 0x80) return pos;
          continue;
        }
        if (starts("\"\"\"")) {
          in = In::Code;
          advance(closing('"'));
          continue;
        }
        break;
      case In::MultiLiteral:
        if (starts("'''")) {
          in = In::Code;
          advance(closing('\''));
          continue;
        }
        break;
    }
    advance(1);
  }
  return std::nullopt;
}

}  // namespace efgsim
