#pragma once
// efgsim view's HTTP API (docs/view.md) on an http::Server: the page's files, GET /state,
// GET /view, POST /command, POST /input, POST /interrupt, GET /frame.png, GET /stream.mjpg and
// GET /download/NAME. Every route is behind the server's token and Host/Origin checks; the
// requests that change the session (command, input, interrupt) are the driver's only (409 for
// the others).
#include <string_view>
#include <vector>

#include "tools/view/driver_lease.hpp"
#include "tools/view/http_server.hpp"
#include "tools/view/view_loop.hpp"

namespace efgsim {

void addViewRoutes(http::Server& server, ViewLoop& loop, DriverLease& lease);

// The page's files, compiled in (tools/view/page/, embedded at build time).
struct PageFile {
  const char* path;  // "/", "/view.js", "/view.css"
  const char* contentType;
  std::string_view body;
};
const std::vector<PageFile>& pageFiles();

}  // namespace efgsim
