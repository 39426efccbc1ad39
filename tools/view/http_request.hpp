// One HTTP/1.1 request parsed from the front of a byte buffer (RFC 9112), for the view server.
// Everything that reaches it is hostile: every size is bounded by Limits before anything is
// copied, every malformed input is a Parse::Bad with the status to answer, nothing throws on
// input and nothing is read beyond the bytes given. docs/view.md, "HTTP layer".
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace efgsim::http {

// The largest request accepted, per part [bytes, or lines for headerCount].
struct Limits {
  std::size_t requestLine = 8192;   // method SP target SP version, without CRLF; beyond: 414
  std::size_t headerBytes = 16384;  // the header lines with their CRLFs and the empty line; 431
  std::size_t headerCount = 64;     // header lines; beyond: 431
  std::size_t body = 1 << 20;       // Content-Length; beyond: 413
};

struct Request {
  std::string method, target, path;  // path: target before '?', percent-decoded, starts with '/'
  std::string version;               // "HTTP/1.1" or "HTTP/1.0"
  std::vector<std::pair<std::string, std::string>> query;    // decoded ('+' is a space)
  std::vector<std::pair<std::string, std::string>> headers;  // names lower-cased, values trimmed
  std::string body;

  const std::string* header(std::string_view lowerName) const;  // the first, or nullptr
  const std::string* param(std::string_view name) const;        // query parameter, or nullptr
  // HTTP/1.1 unless "Connection: close"; HTTP/1.0 only with "Connection: keep-alive".
  bool keepAlive() const;
};

enum class Parse { Complete, NeedMore, Bad };

struct ParseResult {
  Parse status = Parse::NeedMore;
  int httpStatus = 0;        // Bad: the status to answer (400, 411, 413, 414, 431, 501, 505)
  std::string reason;        // Bad: what was wrong, for the response body
  std::size_t consumed = 0;  // Complete: the request's size in bytes (the next one starts there)
  // NeedMore: parsing again cannot change the verdict before bytes.size() reaches this or a
  // '\n' arrives (the server's guard against re-parsing a slow client's head byte by byte).
  std::size_t needed = 0;
};

// Parses one request from the front of `bytes` (HTTP/1.0 and 1.1; Content-Length bodies only:
// Transfer-Encoding is refused with 501, a POST or PUT without Content-Length with 411; 400 for
// bad syntax, including a bare LF or CR, a NUL, obs-fold, a target that is not origin-form or
// has dot segments, a bad percent escape, a second Host or differing Content-Lengths; 414 a
// too-long request line, 431 headers too large or too many, 413 a too-large body, 505 other
// versions). `out` is filled only on Complete.
ParseResult parseRequest(std::string_view bytes, Request& out, const Limits& limits = {});

// Percent-decoding of a path (plusIsSpace = false) or a query part (true); false on a bad
// escape or a decoded NUL.
bool percentDecode(std::string_view in, bool plusIsSpace, std::string& out);

}  // namespace efgsim::http
