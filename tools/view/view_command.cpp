#include "tools/view/view_command.hpp"

#include <cstdio>
#include <fmt/format.h>
#include <stdexcept>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/random.h>

#include "render/gl_context.hpp"
#include "tools/common/exit_status.hpp"
#include "tools/common/input_error.hpp"
#include "tools/common/interrupt.hpp"
#include "tools/view/driver_lease.hpp"
#include "tools/view/http_server.hpp"
#include "tools/view/view_loop.hpp"
#include "tools/view/view_routes.hpp"
#include "tools/common/messages.hpp"

namespace efgsim {

std::string randomToken() {
  unsigned char b[32];
  std::size_t got = 0;
  while (got < sizeof b) {
    const ssize_t n = ::getrandom(b + got, sizeof b - got, 0);
    if (n < 0) throw std::runtime_error("getrandom failed: no token can be made");
    got += static_cast<std::size_t>(n);
  }
  std::string out;
  for (unsigned char c : b) out += fmt::format("{:02x}", c);
  return out;
}

namespace {

ViewOptions loopOptions(const ViewCommandOptions& o) {
  ViewOptions v;
  v.scene = o.scene;
  v.sets = o.sets;
  v.gl = o.gl;
  v.fps = o.fps;
  char x = 0;
  int n = 0;
  if (std::sscanf(o.size.c_str(), "%d%c%d%n", &v.width, &x, &v.height, &n) != 3 || x != 'x' ||
      n != static_cast<int>(o.size.size()) || v.width < 320 || v.height < 240 || v.width > 3840 ||
      v.height > 2160 || v.width % 2 || v.height % 2)
    throw InputError("--size " + o.size, "", "expected WxH, even, 320x240 to 3840x2160");
  if (!render::parseGlBackend(o.gl))
    throw InputError("--gl " + o.gl, "", "expected auto, egl or osmesa");
  if (!(o.fps >= 1.0 && o.fps <= 120.0)) throw InputError("--fps", "", "expected 1 to 120");
  if (o.port < 0 || o.port > 65535) throw InputError("--port", "", "expected 0 to 65535");
  return v;
}

// The numeric address to listen on: `localhost` is 127.0.0.1 (the server accepts both names
// in Host then); anything else must be a numeric IPv4 or IPv6 address (no name lookup: what a
// name resolves to can change under the server's Host check). InputError otherwise.
std::string bindAddress(const std::string& bind) {
  if (bind == "localhost") return "127.0.0.1";
  unsigned char buf[sizeof(in6_addr)];
  if (::inet_pton(AF_INET, bind.c_str(), buf) == 1 || ::inet_pton(AF_INET6, bind.c_str(), buf) == 1)
    return bind;
  throw InputError("--bind " + bind, "",
                   "expected localhost or a numeric IPv4 or IPv6 address (127.0.0.1, ::1, "
                   "0.0.0.0, a local interface's address)");
}

// The address as a browser writes it: [::1] for IPv6.
std::string hostPart(const std::string& bind) {
  return bind.find(':') != std::string::npos ? "[" + bind + "]" : bind;
}

// Whether a numeric address (bindAddress) is this machine only: 127.0.0.0/8, ::1, or an
// IPv4-mapped 127.x (::ffff:127.0.0.1).
bool loopback(const std::string& bind) {
  in_addr v4{};
  in6_addr v6{};
  if (::inet_pton(AF_INET, bind.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  if (::inet_pton(AF_INET6, bind.c_str(), &v6) != 1) return false;
  if (IN6_IS_ADDR_LOOPBACK(&v6)) return true;
  return IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127;
}

}  // namespace

int runView(const ViewCommandOptions& o) {
  const ViewOptions v = loopOptions(o);
  const std::string bind = bindAddress(o.bind);
  StopOnInterrupt handler(StopOnInterrupt::Signals::IntAndTerm);
  clearStop();
  ViewLoop loop(v, stopFlag());  // SceneError: the caller reports it
  http::ServerOptions so;
  so.bind = bind;
  so.port = o.port;
  so.token = randomToken();
  std::unique_ptr<http::Server> server;
  try {
    server = std::make_unique<http::Server>(so);
  } catch (const std::exception& e) {
    printError("efgsim view: {}\n", e.what());
    return kExitOutput;
  }
  DriverLease lease;
  addViewRoutes(*server, loop, lease);
  if (!loopback(bind))
    printError(
        "efgsim view: warning: serving on {}, not only this machine: anyone who can reach "
        "it and learns the address with its token drives the session (prefer the "
        "default 127.0.0.1 and ssh -L)\n",
        bind);
  server->start();
  const std::string url =
      fmt::format("http://{}:{}/?token={}", hostPart(bind), server->port(), so.token);
  fmt::print("efgsim view: {} ({}x{} at {:g} frames/s)\n{}\n", o.scene, v.width, v.height, v.fps,
             url);
  printError(
      "efgsim view: open the address above in a browser (over SSH: ssh -L {0}:{1}:{0} "
      "HOST, then open it locally); Ctrl-C ends the session\n",
      server->port(), hostPart(bind));
  std::fflush(stdout);
  std::string ending;
  try {
    ending = loop.run();
  } catch (const render::RenderError& e) {
    server->stop();
    printError("efgsim view: {}\n", e.what());
    return kExitOutput;
  }
  server->stop();
  printError("{}\n", ending);
  return kExitDone;
}

}  // namespace efgsim
