#include "tools/view/view_routes.hpp"

#include <cctype>
#include <cstdlib>
#include <fmt/format.h>

#include "tools/common/exit_status.hpp"
#include "tools/view/imgui_input.hpp"

namespace efgsim {
namespace {

http::Response text(int status, std::string body) {
  http::Response r;
  r.status = status;
  r.body = std::move(body);
  if (!r.body.empty() && r.body.back() != '\n') r.body += '\n';
  return r;
}

http::Response json(std::string body) {
  http::Response r;
  r.contentType = "application/json";
  r.body = std::move(body);
  return r;
}

// The client's id: header x-efgsim-client or ?client=, letters, digits, '-' and '_' only (at
// most 64); "" for a client that names none (curl).
std::string clientOf(const http::Request& q) {
  const std::string* c = q.header("x-efgsim-client");
  if (!c) c = q.param("client");
  if (!c || c->size() > 64) return {};
  for (const char ch : *c)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_')) return {};
  return *c;
}

// 409 unless the client drives (it takes a free or lapsed lease).
bool drives(DriverLease& lease, const http::Request& q, http::Response& refused) {
  if (lease.claim(clientOf(q))) return true;
  refused = text(409,
                 "another client drives this session; this one watches (the lease passes "
                 "after 10 s without use)");
  return false;
}

// The HTTP status of an inspect command's exit-status class.
int statusOf(int exitClass) {
  switch (exitClass) {
    case kExitDone:
      return 200;
    case kExitInput:
      return 400;  // a bad command or argument: the inspect error is the body
    case kExitSolver:
      return 422;  // the solver failed; the state is the last good one
    case kExitInterrupted:
      return 409;
    default:
      return 500;  // an output could not be written
  }
}

// A POST /command body is one command line.
bool oneLine(const std::string& body, std::string& line) {
  line = body;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  return line.find('\n') == std::string::npos && line.size() <= 4096;
}

}  // namespace

void addViewRoutes(http::Server& server, ViewLoop& loop, DriverLease& lease) {
  for (const PageFile& f : pageFiles()) {
    const PageFile file = f;
    server.route("GET", file.path, [file](const http::Request& q) {
      http::Response r;
      r.contentType = file.contentType;
      r.body = std::string(file.body);
      // The page's own requests for its script and style carry the token the gate accepted
      // (hex digits: nothing to escape).
      const std::string* token = q.param("token");
      if (!token) token = q.header("x-efgsim-token");
      const std::string mark = "{{token}}";
      for (std::size_t at; token && (at = r.body.find(mark)) != std::string::npos;)
        r.body.replace(at, mark.size(), *token);
      // The page loads only itself, its frames and its API.
      r.headers.emplace_back("Content-Security-Policy",
                             "default-src 'self'; img-src 'self' blob:; frame-ancestors 'none'");
      return r;
    });
  }
  server.route("GET", "/state", [&loop](const http::Request&) { return json(loop.stateJson()); });
  server.route("GET", "/view", [&loop, &lease](const http::Request& q) {
    long since = 0;
    if (const std::string* s = q.param("since")) since = std::strtol(s->c_str(), nullptr, 10);
    std::string body = loop.viewJson(since);
    // Whether the asking client drives, for the page's status line.
    body.insert(body.size() - 1, fmt::format(",\"driving\":{}", lease.holds(clientOf(q))));
    return json(std::move(body));
  });
  server.route("POST", "/command", [&loop, &lease](const http::Request& q) {
    http::Response refused;
    if (!drives(lease, q, refused)) return refused;
    std::string line;
    if (!oneLine(q.body, line)) return text(400, "the body must be one command line");
    try {
      const ViewLoop::Reply r = loop.command(line);
      return text(statusOf(r.status), r.text);
    } catch (const ViewUnavailable& e) {
      return text(503, e.what());
    }
  });
  server.route("POST", "/input", [&loop, &lease](const http::Request& q) {
    http::Response refused;
    if (!drives(lease, q, refused)) return refused;
    try {
      if (!loop.input(parseInputEvents(q.body, loop.width(), loop.height())))
        return text(429, "too many input events are pending");
    } catch (const InputParseError& e) {
      return text(400, e.what());
    }
    return text(200, "ok");
  });
  server.route("POST", "/interrupt", [&loop, &lease](const http::Request& q) {
    http::Response refused;
    if (!drives(lease, q, refused)) return refused;
    loop.interruptCommand();
    return text(200, "ok");
  });
  server.route("GET", "/frame.png", [&loop](const http::Request&) {
    try {
      http::Response r;
      r.contentType = "image/png";
      r.body = loop.framePng();
      return r;
    } catch (const ViewUnavailable& e) {
      return text(503, e.what());
    }
  });
  for (const char* name : {"snapshot.png", "recording.mp4", "checkpoint.json"}) {
    const std::string n = name;
    server.route("GET", "/download/" + n, [&loop, n](const http::Request&) {
      const auto bytes = loop.download(n);
      if (!bytes) return text(404, n + " has not been made in this session");
      http::Response r;
      r.contentType = n.ends_with(".png")   ? "image/png"
                      : n.ends_with(".mp4") ? "video/mp4"
                                            : "application/json";
      r.body = *bytes;
      r.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + n + "\"");
      return r;
    });
  }
  server.stream("/stream.mjpg", [&loop](const http::Request&, http::Stream& out) {
    http::serveMjpeg(loop.frames(), out);
  });
}

}  // namespace efgsim
