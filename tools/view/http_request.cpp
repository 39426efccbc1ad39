// The request parser: request line, header lines, Content-Length body (RFC 9112 sections 2-6).
// Strict where the RFC allows leniency (a bare LF or CR, obs-fold, whitespace before a colon,
// a second Host, differing Content-Lengths): each is 400, since a lenient reading that differs
// from a proxy's is how requests are smuggled.
#include "tools/view/http_request.hpp"

#include <algorithm>
#include <array>
#include <cstdint>

namespace efgsim::http {

namespace {

// RFC 9110 5.6.2: tchar = "!" / "#" / "$" / "%" / "&" / "'" / "*" / "+" / "-" / "." / "^" / "_"
// / "`" / "|" / "~" / DIGIT / ALPHA.
bool isTchar(unsigned char c) {
  if ((c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z')) return true;
  constexpr std::string_view kOthers = "!#$%&'*+-.^_`|~";
  return kOthers.find(static_cast<char>(c)) != std::string_view::npos;
}

char lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

ParseResult bad(int status, std::string reason) {
  ParseResult r;
  r.status = Parse::Bad;
  r.httpStatus = status;
  r.reason = std::move(reason);
  return r;
}

ParseResult needMore(std::size_t needed) {
  ParseResult r;
  r.needed = needed;
  return r;
}

enum class LineStatus { Ok, Incomplete, TooLong, Bad };

// The line starting at `pos`, at most `maxLen` bytes before its CRLF: `line` without the CRLF
// and `next` after it (Incomplete: the size at which to look again). A LF without CR, a CR
// without LF or a NUL is Bad.
LineStatus nextLine(std::string_view bytes, std::size_t pos, std::size_t maxLen,
                    std::string_view& line, std::size_t& next) {
  // The CR of a line within the limit is at pos + maxLen at the latest.
  const std::size_t window = std::min(bytes.size(), pos + maxLen + 1);
  for (std::size_t i = pos; i < window; ++i) {
    const char c = bytes[i];
    if (c == '\0') return LineStatus::Bad;
    if (c == '\n') return LineStatus::Bad;  // a CR-LF pair is taken at the CR
    if (c != '\r') continue;
    if (i - pos > maxLen) return LineStatus::TooLong;
    if (i + 1 >= bytes.size()) {
      next = i + 2;  // Incomplete: the size at which the verdict can change
      return LineStatus::Incomplete;
    }
    if (bytes[i + 1] != '\n') return LineStatus::Bad;
    line = bytes.substr(pos, i - pos);
    next = i + 2;
    return LineStatus::Ok;
  }
  if (window == pos + maxLen + 1) return LineStatus::TooLong;
  next = pos + maxLen + 1;
  return LineStatus::Incomplete;
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// A path whose segments include "." or "..": refused rather than normalised (nothing is served
// by file name, and a refusal cannot be mistaken for a different file).
bool hasDotSegment(std::string_view path) {
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t end = path.find('/', start);
    if (end == std::string_view::npos) end = path.size();
    const std::string_view seg = path.substr(start, end - start);
    if (seg == "." || seg == "..") return true;
    start = end + 1;
  }
  return false;
}

// Request line (RFC 9112 3): method SP request-target SP HTTP-version, single spaces.
ParseResult parseRequestLine(std::string_view line, Request& req) {
  const std::size_t sp1 = line.find(' ');
  const std::size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos)
    return bad(400, "malformed request line");
  const std::string_view method = line.substr(0, sp1);
  const std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
  const std::string_view version = line.substr(sp2 + 1);
  if (method.empty() || method.size() > 32 ||
      !std::all_of(method.begin(), method.end(), [](char c) { return isTchar(c); }))
    return bad(400, "malformed method");
  const bool versionSyntax = version.size() == 8 && version.substr(0, 5) == "HTTP/" &&
                             version[5] >= '0' && version[5] <= '9' && version[6] == '.' &&
                             version[7] >= '0' && version[7] <= '9';
  if (!versionSyntax) return bad(400, "malformed HTTP version");
  if (version != "HTTP/1.1" && version != "HTTP/1.0") return bad(505, "HTTP version not supported");
  if (target.empty() || target[0] != '/') return bad(400, "the target must be a path ('/...')");
  for (char c : target)
    if (static_cast<unsigned char>(c) <= 0x20 || static_cast<unsigned char>(c) >= 0x7f || c == '#')
      return bad(400, "invalid character in the target");
  req.method = method;
  req.target = target;
  req.version = version;
  const std::size_t q = target.find('?');
  if (!percentDecode(target.substr(0, q), false, req.path)) return bad(400, "bad percent escape");
  if (req.path.empty() || req.path[0] != '/' || hasDotSegment(req.path))
    return bad(400, "the path has dot segments");
  if (q == std::string_view::npos) return {};
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const std::size_t amp = rest.find('&');
    const std::string_view part = rest.substr(0, amp);
    rest = amp == std::string_view::npos ? std::string_view{} : rest.substr(amp + 1);
    if (part.empty()) continue;
    const std::size_t eq = part.find('=');
    std::string key, value;
    if (!percentDecode(part.substr(0, eq), true, key) ||
        (eq != std::string_view::npos && !percentDecode(part.substr(eq + 1), true, value)))
      return bad(400, "bad percent escape in the query");
    req.query.emplace_back(std::move(key), std::move(value));
  }
  return {};
}

// field-line = field-name ":" OWS field-value OWS (RFC 9112 5); no obs-fold, no space before
// the colon, no control character but HT in the value.
ParseResult parseHeaderLine(std::string_view line, Request& req) {
  if (line[0] == ' ' || line[0] == '\t') return bad(400, "obsolete line folding");
  const std::size_t colon = line.find(':');
  if (colon == std::string_view::npos || colon == 0) return bad(400, "malformed header line");
  const std::string_view name = line.substr(0, colon);
  if (!std::all_of(name.begin(), name.end(), [](char c) { return isTchar(c); }))
    return bad(400, "malformed header name");
  std::string_view value = line.substr(colon + 1);
  while (!value.empty() && (value.front() == ' ' || value.front() == '\t')) value.remove_prefix(1);
  while (!value.empty() && (value.back() == ' ' || value.back() == '\t')) value.remove_suffix(1);
  for (char c : value) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\t') || u == 0x7f) return bad(400, "control character in a header");
  }
  std::string lowered(name);
  for (char& c : lowered) c = lower(c);
  req.headers.emplace_back(std::move(lowered), std::string(value));
  return {};
}

// After the head: Host, Transfer-Encoding and Content-Length (RFC 9112 3.2, 6.1-6.3).
ParseResult checkFraming(const Request& req, const Limits& limits, std::size_t& length) {
  std::size_t hosts = 0;
  const std::string* contentLength = nullptr;
  for (const auto& [name, value] : req.headers) {
    if (name == "host") ++hosts;
    if (name == "transfer-encoding") return bad(501, "Transfer-Encoding is not supported");
    if (name != "content-length") continue;
    if (value.empty() ||
        !std::all_of(value.begin(), value.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return bad(400, "malformed Content-Length");
    if (contentLength && *contentLength != value) return bad(400, "differing Content-Lengths");
    contentLength = &value;
  }
  if (hosts > 1) return bad(400, "more than one Host header");
  if (hosts == 0 && req.version == "HTTP/1.1") return bad(400, "no Host header");
  length = 0;
  if (!contentLength) {
    if (req.method == "POST" || req.method == "PUT" || req.method == "PATCH")
      return bad(411, "Content-Length required");
    return {};
  }
  const std::size_t first = contentLength->find_first_not_of('0');
  const std::string_view digits = first == std::string::npos
                                      ? std::string_view{}
                                      : std::string_view(*contentLength).substr(first);
  if (digits.size() > 18) return bad(413, "request body too large");
  std::uint64_t n = 0;
  for (char c : digits) n = n * 10 + static_cast<std::uint64_t>(c - '0');
  if (n > limits.body) return bad(413, "request body too large");
  length = static_cast<std::size_t>(n);
  return {};
}

}  // namespace

const std::string* Request::header(std::string_view lowerName) const {
  for (const auto& [name, value] : headers)
    if (name == lowerName) return &value;
  return nullptr;
}

const std::string* Request::param(std::string_view name) const {
  for (const auto& [key, value] : query)
    if (key == name) return &value;
  return nullptr;
}

bool Request::keepAlive() const {
  bool close = false, keep = false;
  for (const auto& [name, value] : headers) {
    if (name != "connection") continue;
    std::string_view rest = value;
    while (!rest.empty()) {
      const std::size_t comma = rest.find(',');
      std::string_view token = rest.substr(0, comma);
      rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
      while (!token.empty() && (token.front() == ' ' || token.front() == '\t'))
        token.remove_prefix(1);
      while (!token.empty() && (token.back() == ' ' || token.back() == '\t'))
        token.remove_suffix(1);
      close = close || equalsIgnoreCase(token, "close");
      keep = keep || equalsIgnoreCase(token, "keep-alive");
    }
  }
  if (close) return false;
  return version == "HTTP/1.1" || keep;
}

bool percentDecode(std::string_view in, bool plusIsSpace, std::string& out) {
  out.clear();
  out.reserve(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    char c = in[i];
    if (c == '%') {
      if (i + 2 >= in.size()) return false;
      const int hi = hexValue(in[i + 1]), lo = hexValue(in[i + 2]);
      if (hi < 0 || lo < 0) return false;
      c = static_cast<char>(hi * 16 + lo);
      if (c == '\0') return false;
      i += 2;
    } else if (c == '+' && plusIsSpace) {
      c = ' ';
    }
    out.push_back(c);
  }
  return true;
}

ParseResult parseRequest(std::string_view bytes, Request& out, const Limits& limits) {
  Request req;
  std::string_view line;
  std::size_t pos = 0;
  switch (nextLine(bytes, 0, limits.requestLine, line, pos)) {
    case LineStatus::Incomplete:
      return needMore(pos);
    case LineStatus::TooLong:
      return bad(414, "request line too long");
    case LineStatus::Bad:
      return bad(400, "bare LF, bare CR or NUL in the request line");
    case LineStatus::Ok:
      break;
  }
  if (ParseResult r = parseRequestLine(line, req); r.status == Parse::Bad) return r;
  const std::size_t headStart = pos;
  std::size_t count = 0;
  for (;;) {
    const std::size_t used = pos - headStart;
    if (limits.headerBytes < used + 2) return bad(431, "request headers too large");
    const std::size_t maxLen = limits.headerBytes - used - 2;
    std::size_t next = 0;
    switch (nextLine(bytes, pos, maxLen, line, next)) {
      case LineStatus::Incomplete:
        return needMore(next);
      case LineStatus::TooLong:
        return bad(431, "request headers too large");
      case LineStatus::Bad:
        return bad(400, "bare LF, bare CR or NUL in the headers");
      case LineStatus::Ok:
        break;
    }
    pos = next;
    if (line.empty()) break;
    if (++count > limits.headerCount) return bad(431, "too many request headers");
    if (ParseResult r = parseHeaderLine(line, req); r.status == Parse::Bad) return r;
  }
  std::size_t length = 0;
  if (ParseResult r = checkFraming(req, limits, length); r.status == Parse::Bad) return r;
  if (bytes.size() - pos < length) return needMore(pos + length);
  req.body = bytes.substr(pos, length);
  ParseResult r;
  r.status = Parse::Complete;
  r.consumed = pos + length;
  out = std::move(req);
  return r;
}

}  // namespace efgsim::http
