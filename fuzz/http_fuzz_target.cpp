// The fuzz target of the view's request parser (tools/view/http_request.hpp): arbitrary bytes,
// parsed with the default limits and with tiny ones. It may never crash, read out of bounds or
// allocate beyond the limits; a verdict must be consistent with the bytes (asserted here).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "tools/view/http_request.hpp"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

// The invariants of one verdict on `bytes` under `limits`.
void parseAndCheck(std::string_view bytes, const efgsim::http::Limits& limits) {
  using efgsim::http::Parse;
  efgsim::http::Request req;
  const efgsim::http::ParseResult r = efgsim::http::parseRequest(bytes, req, limits);
  switch (r.status) {
    case Parse::Bad: {
      const int s = r.httpStatus;
      check(s == 400 || s == 411 || s == 413 || s == 414 || s == 431 || s == 501 || s == 505);
      check(!r.reason.empty());
      return;
    }
    case Parse::NeedMore:
      check(r.needed > bytes.size());  // re-parsing before that is of no use
      return;
    case Parse::Complete:
      break;
  }
  check(r.consumed > 0 && r.consumed <= bytes.size());
  check(!req.path.empty() && req.path[0] == '/');
  check(req.path.find('\0') == std::string::npos);
  check(req.version == "HTTP/1.1" || req.version == "HTTP/1.0");
  check(req.target.size() <= limits.requestLine);
  check(req.body.size() <= limits.body);
  check(req.headers.size() <= limits.headerCount);
  const std::string* length = req.header("content-length");
  check(length ? std::stoull(*length) == req.body.size() : req.body.empty());
  check(bytes.substr(r.consumed - req.body.size(), req.body.size()) == req.body);
  for (const auto& [name, value] : req.headers) {
    check(!name.empty() &&
          name.find_first_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ :\r\n") == std::string::npos);
    check(value.find_first_of("\r\n") == std::string::npos);
    check(value.empty() || (value.front() != ' ' && value.back() != ' '));
  }
  check(!req.header("transfer-encoding"));
  // The same bytes cut before the end are never a different complete request.
  efgsim::http::Request shorter;
  check(efgsim::http::parseRequest(bytes.substr(0, r.consumed - 1), shorter, limits).status !=
        Parse::Complete);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  parseAndCheck(bytes, efgsim::http::Limits{});
  efgsim::http::Limits tiny;
  tiny.requestLine = 24;
  tiny.headerBytes = 48;
  tiny.headerCount = 3;
  tiny.body = 8;
  parseAndCheck(bytes, tiny);
  return 0;
}
