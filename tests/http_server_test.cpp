// The view's HTTP layer (tools/view/): the parser against the RFC's rules, and a real server on
// port 0 driven by a raw-socket client written here, so that what is tested is bytes on a
// socket, not the server's own idea of a request.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tools/view/frame_channel.hpp"
#include "tools/view/http_request.hpp"
#include "tools/view/http_server.hpp"
#include "tools/view/http_client.hpp"

using namespace efgsim::http;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kToken = "0123456789abcdef0123456789abcdef";

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Response text(std::string body) {
  Response r;
  r.body = std::move(body);
  return r;
}

class HttpServer : public ::testing::Test {
 protected:
  static ServerOptions options() {
    ServerOptions o;
    o.token = kToken;
    o.readTimeoutMs = 2000;
    o.writeTimeoutMs = 300;
    o.idleTimeoutMs = 2000;
    o.limits.body = 4096;
    return o;
  }
  void startServer(ServerOptions o = options()) {
    server = std::make_unique<Server>(std::move(o));
    server->route("GET", "/hello", [](const Request&) { return text("hello"); });
    server->route("GET", "/n",
                  [](const Request& r) { return text(r.param("n") ? *r.param("n") : "-"); });
    server->route("POST", "/echo", [](const Request& r) { return text(r.body); });
    server->route("GET", "/boom",
                  [](const Request&) -> Response { throw std::runtime_error("kaput"); });
    server->stream("/live", [this](const Request&, Stream& out) { serveMjpeg(channel, out); });
    server->start();
  }
  std::string host() const { return "127.0.0.1:" + std::to_string(server->port()); }
  // A well-formed GET with the token in the query and the right Host, plus `extra` header lines.
  std::string get(const std::string& path, const std::string& extra = "") const {
    const char* sep = path.find('?') == std::string::npos ? "?" : "&";
    return "GET " + path + sep + "token=" + kToken + " HTTP/1.1\r\nHost: " + host() + "\r\n" +
           extra + "\r\n";
  }
  Reply once(const std::string& request) {
    Client c(server->port());
    c.send(request);
    return c.read();
  }
  // Waits up to `ms` for connections() to reach n.
  bool connectionsReach(std::size_t n, double ms) {
    const auto t0 = Clock::now();
    while (server->connections() != n && msSince(t0) < ms)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return server->connections() == n;
  }

  FrameChannel channel;
  std::unique_ptr<Server> server;
};

}  // namespace

// ---- the parser ----------------------------------------------------------------------------

TEST(HttpRequest, ParsesPathQueryHeadersAndBody) {
  const std::string bytes =
      "POST /a%20b/c?x=1&y=two+words&z=%2F&flag HTTP/1.1\r\nHost: h:1\r\nX-Thing:  v  \r\n"
      "Content-Length: 5\r\n\r\nhelloGET /next";
  Request req;
  const ParseResult r = parseRequest(bytes, req);
  ASSERT_EQ(r.status, Parse::Complete) << r.reason;
  EXPECT_EQ(r.consumed, bytes.find("GET /next"));
  EXPECT_EQ(req.method, "POST");
  EXPECT_EQ(req.path, "/a b/c");
  ASSERT_NE(req.param("y"), nullptr);
  EXPECT_EQ(*req.param("y"), "two words");
  EXPECT_EQ(*req.param("z"), "/");
  EXPECT_EQ(*req.param("flag"), "");
  EXPECT_EQ(req.param("none"), nullptr);
  ASSERT_NE(req.header("x-thing"), nullptr);
  EXPECT_EQ(*req.header("x-thing"), "v");
  EXPECT_EQ(req.body, "hello");
  EXPECT_TRUE(req.keepAlive());
}

TEST(HttpRequest, NeedsMoreUntilTheBodyHasArrived) {
  const std::string bytes = "POST /e HTTP/1.1\r\nHost: h\r\nContent-Length: 10\r\n\r\n0123456789";
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    Request req;
    const ParseResult r = parseRequest(std::string_view(bytes).substr(0, n), req);
    EXPECT_EQ(r.status, Parse::NeedMore) << "prefix of " << n << " bytes";
    EXPECT_GT(r.needed, n);
  }
  Request req;
  EXPECT_EQ(parseRequest(bytes, req).status, Parse::Complete);
}

// Each case is refused with the status RFC 9110/9112 (or this server's stricter reading) gives.
TEST(HttpRequest, RefusesMalformedAndOversizedRequestsWithTheirStatus) {
  const std::string h = "Host: h\r\n";
  const std::vector<std::pair<std::string, int>> cases = {
      {"GET / HTTP/1.1\n" + h + "\r\n", 400},        // bare LF
      {"GET / HTTP/1.1\r\nHost: h\n\r\n", 400},      // bare LF in a header
      {"GET / HTTP/1.1\r\nHo\rst: h\r\n\r\n", 400},  // bare CR
      {std::string("GET /a\0b HTTP/1.1\r\n", 19) + h + "\r\n", 400},
      {"GET / HTTP/2.0\r\n" + h + "\r\n", 505},
      {"GET / HTTP/1.x\r\n" + h + "\r\n", 400},
      {"GET  / HTTP/1.1\r\n" + h + "\r\n", 400},         // two spaces
      {"GET http://h/ HTTP/1.1\r\n" + h + "\r\n", 400},  // absolute form
      {"GET /%zz HTTP/1.1\r\n" + h + "\r\n", 400},
      {"GET /%00 HTTP/1.1\r\n" + h + "\r\n", 400},
      {"GET /a/../b HTTP/1.1\r\n" + h + "\r\n", 400},
      {"GET /a/%2e%2e/b HTTP/1.1\r\n" + h + "\r\n", 400},
      {"G(T / HTTP/1.1\r\n" + h + "\r\n", 400},
      {"GET / HTTP/1.1\r\n\r\n", 400},                         // no Host
      {"GET / HTTP/1.1\r\n" + h + h + "\r\n", 400},            // two Hosts
      {"GET / HTTP/1.1\r\n" + h + "X : y\r\n\r\n", 400},       // space before the colon
      {"GET / HTTP/1.1\r\n" + h + "X: y\r\n z\r\n\r\n", 400},  // obs-fold
      {"GET / HTTP/1.1\r\n" + h + "X: a\x01z\r\n\r\n", 400},
      {"POST / HTTP/1.1\r\n" + h + "\r\n", 411},
      {"POST / HTTP/1.1\r\n" + h + "Transfer-Encoding: chunked\r\n\r\n", 501},
      {"POST / HTTP/1.1\r\n" + h + "Content-Length: 1\r\nContent-Length: 2\r\n\r\nab", 400},
      {"POST / HTTP/1.1\r\n" + h + "Content-Length: -1\r\n\r\n", 400},
      {"POST / HTTP/1.1\r\n" + h + "Content-Length: 1 2\r\n\r\n", 400},
      {"POST / HTTP/1.1\r\n" + h + "Content-Length: 99999999999999999999999999\r\n\r\n", 413},
      {"POST / HTTP/1.1\r\n" + h + "Content-Length: 1048577\r\n\r\n", 413},
      {"GET /" + std::string(8200, 'a') + " HTTP/1.1\r\n" + h + "\r\n", 414},
      {"GET / HTTP/1.1\r\n" + h + "X: " + std::string(16400, 'a') + "\r\n\r\n", 431},
  };
  for (const auto& [bytes, status] : cases) {
    Request req;
    const ParseResult r = parseRequest(bytes, req);
    EXPECT_EQ(r.status, Parse::Bad) << bytes.substr(0, 60);
    EXPECT_EQ(r.httpStatus, status) << bytes.substr(0, 60) << ": " << r.reason;
  }
}

TEST(HttpRequest, OversizeIsRefusedBeforeTheHeadIsComplete) {
  Request req;
  EXPECT_EQ(parseRequest("GET /" + std::string(9000, 'a'), req).httpStatus, 414);
  std::string many = "GET / HTTP/1.1\r\n";
  for (int i = 0; i < 65; ++i) many += "X-" + std::to_string(i) + ": v\r\n";
  EXPECT_EQ(parseRequest(many, req).httpStatus, 431);  // no empty line yet
}

// A request line of exactly Limits::requestLine bytes is read, one more byte is 414, also when
// the buffer ends at its CR (the LF still to come).
TEST(HttpRequest, RequestLineLimitIsExact) {
  Limits limits;
  limits.requestLine = 24;
  const auto line = [](std::size_t n) { return "GET /" + std::string(n - 14, 'a') + " HTTP/1.0"; };
  ASSERT_EQ(line(24).size(), 24u);
  Request req;
  EXPECT_EQ(parseRequest(line(24) + "\r\n\r\n", req, limits).status, Parse::Complete);
  EXPECT_EQ(parseRequest(line(24) + "\r", req, limits).status, Parse::NeedMore);
  EXPECT_EQ(parseRequest(line(25) + "\r\n\r\n", req, limits).httpStatus, 414);
  EXPECT_EQ(parseRequest(line(25) + "\r", req, limits).httpStatus, 414);
  EXPECT_EQ(parseRequest(line(25), req, limits).httpStatus, 414);
}

TEST(HttpRequest, KeepAliveFollowsVersionAndConnection) {
  const auto keep = [](const std::string& head) {
    Request req;
    EXPECT_EQ(parseRequest(head + "\r\n", req).status, Parse::Complete) << head;
    return req.keepAlive();
  };
  EXPECT_TRUE(keep("GET / HTTP/1.1\r\nHost: h\r\n"));
  EXPECT_FALSE(keep("GET / HTTP/1.1\r\nHost: h\r\nConnection: foo, Close\r\n"));
  EXPECT_FALSE(keep("GET / HTTP/1.0\r\n"));
  EXPECT_TRUE(keep("GET / HTTP/1.0\r\nConnection: keep-alive\r\n"));
}

TEST(HttpRequest, TokenComparisonIsExact) {
  EXPECT_TRUE(constantTimeEquals("abc", "abc"));
  EXPECT_FALSE(constantTimeEquals("abc", "abd"));
  EXPECT_FALSE(constantTimeEquals("abc", "abcabc"));  // cycling `given` must not match
  EXPECT_FALSE(constantTimeEquals("abc", "ab"));
  EXPECT_FALSE(constantTimeEquals("abc", ""));
  EXPECT_FALSE(constantTimeEquals("", ""));
}

// ---- the server ----------------------------------------------------------------------------

TEST_F(HttpServer, TokenIsRequiredInQueryOrHeader) {
  startServer();
  const std::string plainGet = "GET /hello HTTP/1.1\r\nHost: " + host() + "\r\n";
  EXPECT_EQ(once(plainGet + "\r\n").status, 403);
  EXPECT_EQ(once("GET /hello?token=0123 HTTP/1.1\r\nHost: " + host() + "\r\n\r\n").status, 403);
  std::string wrong = kToken;
  wrong.back() = 'X';
  EXPECT_EQ(once(plainGet + "X-Efgsim-Token: " + wrong + "\r\n\r\n").status, 403);
  const Reply ok = once(get("/hello"));
  EXPECT_EQ(ok.status, 200);
  EXPECT_EQ(ok.body, "hello");
  EXPECT_EQ(once(plainGet + "X-Efgsim-Token: " + kToken + "\r\n\r\n").status, 200);
}

TEST_F(HttpServer, EveryResponseCarriesLengthAndSecurityHeaders) {
  startServer();
  for (const char* path : {"/hello", "/missing"}) {
    const Reply r = once(get(path));
    EXPECT_EQ(r.header("content-length"), std::to_string(r.body.size())) << path;
    EXPECT_EQ(r.header("cache-control"), "no-store");
    EXPECT_EQ(r.header("x-content-type-options"), "nosniff");
    EXPECT_EQ(r.header("referrer-policy"), "no-referrer");
  }
}

TEST_F(HttpServer, WrongHostIsRefusedAgainstDnsRebinding) {
  startServer();
  const std::string port = std::to_string(server->port());
  const auto withHost = [&](const std::string& hostLine) {
    return once(std::string("GET /hello?token=") + kToken + " HTTP/1.1\r\n" + hostLine + "\r\n");
  };
  const Reply evil = withHost("Host: evil.example:" + port + "\r\n");
  EXPECT_EQ(evil.status, 403);
  EXPECT_NE(evil.body.find("wrong Host"), std::string::npos);
  EXPECT_EQ(withHost("Host: 127.0.0.1\r\n").status, 403);
  EXPECT_EQ(withHost("Host: 127.0.0.1:1" + port + "\r\n").status, 403);
  EXPECT_EQ(withHost("Host: localhost:" + port + "\r\n").status, 200);
  EXPECT_EQ(withHost("Host: 127.0.0.1:" + port + "\r\n").status, 200);
  EXPECT_EQ(once(std::string("GET /hello?token=") + kToken + " HTTP/1.0\r\n\r\n").status, 403);
}

TEST_F(HttpServer, ForeignOriginIsRefused) {
  startServer();
  EXPECT_EQ(once(get("/hello", "Origin: http://evil.example\r\n")).status, 403);
  EXPECT_EQ(once(get("/hello", "Origin: null\r\n")).status, 403);
  EXPECT_EQ(once(get("/hello", "Origin: https://" + host() + "\r\n")).status, 403);
  EXPECT_EQ(once(get("/hello", "Origin: http://" + host() + "\r\n")).status, 200);
}

TEST_F(HttpServer, UnknownPathIs404AndWrongMethodIs405WithAllow) {
  startServer();
  EXPECT_EQ(once(get("/nothing")).status, 404);
  const Reply r = once("DELETE /echo?token=" + std::string(kToken) +
                       " HTTP/1.1\r\nHost: " + host() + "\r\n\r\n");
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(r.header("allow"), "POST");
  const Reply s = once("POST /live?token=" + std::string(kToken) + " HTTP/1.1\r\nHost: " + host() +
                       "\r\nContent-Length: 0\r\n\r\n");
  EXPECT_EQ(s.status, 405);
  EXPECT_EQ(s.header("allow"), "GET");
}

TEST_F(HttpServer, HandlerExceptionIs500WithItsMessageOnly) {
  startServer();
  const Reply r = once(get("/boom"));
  EXPECT_EQ(r.status, 500);
  EXPECT_EQ(r.body, "500 Internal Server Error: kaput\n");
  EXPECT_EQ(once(get("/hello")).status, 200);
}

TEST_F(HttpServer, OversizedBodyIs413AndTheServerGoesOn) {
  startServer();  // limits.body = 4096
  const std::string head =
      "POST /echo?token=" + std::string(kToken) + " HTTP/1.1\r\nHost: " + host();
  const Reply big = once(head + "\r\nContent-Length: 4097\r\n\r\n" + std::string(4097, 'x'));
  EXPECT_EQ(big.status, 413);
  const Reply fits = once(head + "\r\nContent-Length: 4096\r\n\r\n" + std::string(4096, 'y'));
  EXPECT_EQ(fits.status, 200);
  EXPECT_EQ(fits.body, std::string(4096, 'y'));
}

TEST_F(HttpServer, MoreThan64HeaderLinesIs431) {
  startServer();
  std::string lines;
  for (int i = 0; i < 63; ++i) lines += "X-H" + std::to_string(i) + ": v\r\n";
  EXPECT_EQ(once(get("/hello", lines)).status, 200);  // 63 + Host = 64
  EXPECT_EQ(once(get("/hello", lines + "X-One-More: v\r\n")).status, 431);
  EXPECT_EQ(once(get("/hello")).status, 200);
}

// 200 malformed requests from a seeded generator: each is answered with its 4xx/5xx (or, when
// incomplete, the connection is closed once the client stops sending), none with a 2xx, and the
// server answers a good request afterwards.
TEST_F(HttpServer, MalformedRequestsGetAnErrorAndTheServerGoesOn) {
  startServer();
  std::mt19937 rng(15);
  const auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  const std::string good = get("/hello");
  int answered = 0, closed = 0;
  for (int i = 0; i < 200; ++i) {
    std::string bytes;
    int expected = 0;  // 0: any 4xx/5xx or a close
    switch (i % 10) {
      case 0:  // random bytes
        for (std::size_t n = 1 + pick(300); n > 0; --n) bytes += static_cast<char>(pick(256));
        break;
      case 1:
        bytes = good.substr(0, 1 + pick(good.size() - 5));
        break;  // truncated
      case 2:
        bytes = "GET / HTTP/" + std::to_string(pick(10)) + "." + std::to_string(2 + pick(8)) +
                "\r\nHost: " + host() + "\r\n\r\n";
        expected = 505;
        break;
      case 3:
        bytes = good.substr(0, good.size() - 2) +
                "Content-Length: " + std::to_string(5000 + pick(1000000000)) + "999\r\n\r\n";
        expected = 413;
        break;
      case 4:
        bytes = good;  // a NUL somewhere in the head
        bytes[pick(bytes.size() - 4)] = '\0';
        expected = 400;
        break;
      case 5:
        bytes = good;  // one bare LF
        bytes.erase(bytes.find("\r\n"), 1);
        expected = 400;
        break;
      case 6:
        bytes = "GET /" + std::string(8200 + pick(4000), 'a') + " HTTP/1.1\r\n\r\n";
        expected = 414;
        break;
      case 7:
        bytes = good.substr(0, good.size() - 2) + "Transfer-Encoding: chunked\r\n\r\n0\r\n\r\n";
        expected = 501;
        break;
      case 8:
        bytes = good.substr(0, good.size() - 2) + std::string(1 + pick(4), ' ') + "X: y\r\n\r\n";
        expected = 400;
        break;
      default:  // random bytes inside a request line
        bytes = good;
        for (int k = 0; k < 3; ++k) bytes[pick(good.find("\r\n"))] = static_cast<char>(pick(32));
        expected = 400;
        break;
    }
    Client c(server->port());
    c.send(bytes);
    c.shutdownWrite();
    const Reply r = c.read();
    if (expected != 0) {
      EXPECT_EQ(r.status, expected) << "request " << i << ": " << bytes.substr(0, 80);
    } else {
      EXPECT_TRUE(r.status == 0 || r.status >= 400) << "request " << i << ": " << r.status;
    }
    (r.status ? answered : closed) += 1;
    EXPECT_TRUE(c.closedByServer()) << "request " << i;
  }
  std::printf("[ measured ] malformed: %d answered with an error, %d closed\n", answered, closed);
  EXPECT_EQ(once(good).status, 200);
  EXPECT_TRUE(connectionsReach(0, 3000));
}

TEST_F(HttpServer, PipelinedRequestsAreAnsweredInOrder) {
  startServer();
  Client c(server->port());
  c.send(get("/n?n=1") + get("/n?n=2") + get("/n?n=3", "Connection: close\r\n"));
  for (const char* n : {"1", "2", "3"}) {
    const Reply r = c.read();
    EXPECT_EQ(r.status, 200);
    EXPECT_EQ(r.body, n);
  }
  EXPECT_TRUE(c.closedByServer());
}

TEST_F(HttpServer, KeepAliveServesManyRequestsOnOneConnection) {
  startServer();
  Client c(server->port());
  for (int i = 0; i < 20; ++i) {
    c.send(get("/n?n=" + std::to_string(i)));
    EXPECT_EQ(c.read().body, std::to_string(i));
  }
  EXPECT_EQ(server->connections(), 1u);
}

TEST_F(HttpServer, ConnectionsBeyondTheLimitGet503) {
  ServerOptions o = options();
  o.maxConnections = 2;
  startServer(o);
  Client a(server->port()), b(server->port());
  a.send(get("/hello"));
  b.send(get("/hello"));
  EXPECT_EQ(a.read().status, 200);
  EXPECT_EQ(b.read().status, 200);
  EXPECT_EQ(once(get("/hello")).status, 503);
}

// Client A asks for the stream and never reads; client B reads everything. A is dropped once
// its buffers are full and a write has waited writeTimeoutMs; B goes on receiving new frames;
// publish() never waits for either (a blocked publish would take at least writeTimeoutMs).
TEST_F(HttpServer, StalledStreamClientIsDroppedWhileAnotherKeepsReceiving) {
  startServer();  // writeTimeoutMs = 300
  Client stalled(server->port(), 4096);
  stalled.send(get("/live"));
  Client reader(server->port());
  reader.send(get("/live"));
  std::atomic<long> lastSeq{0};
  std::atomic<bool> readerOk{true};
  std::thread readThread([&] {
    std::string& buf = reader.buffer();
    while (readerOk) {
      const std::size_t seqAt = buf.find("X-Efgsim-Seq: ");
      const std::size_t end = buf.find("\r\n\r\n", seqAt == std::string::npos ? 0 : seqAt);
      if (seqAt == std::string::npos || end == std::string::npos) {
        if (!reader.fill()) readerOk = false;
        continue;
      }
      const std::size_t lenAt = buf.rfind("Content-Length: ", seqAt);
      const std::size_t length = std::stoul(buf.substr(lenAt + 16));
      while (buf.size() < end + 4 + length && readerOk)
        if (!reader.fill()) readerOk = false;
      lastSeq = std::stol(buf.substr(seqAt + 14));
      buf.erase(0, std::min(buf.size(), end + 4 + length));
    }
  });
  ASSERT_TRUE(connectionsReach(2, 3000));
  const std::string jpeg(64 << 10, '\xff');
  double maxPublishMs = 0;
  long seqAtDrop = -1;
  const auto t0 = Clock::now();
  double dropMs = -1;
  while (msSince(t0) < 8000) {
    auto f = std::make_shared<Frame>();
    f->jpeg = jpeg;
    const auto p0 = Clock::now();
    const long seq = channel.publish(std::move(f));
    maxPublishMs = std::max(maxPublishMs, msSince(p0));
    if (seqAtDrop < 0 && server->connections() == 1) {
      seqAtDrop = seq;
      dropMs = msSince(t0);
    }
    if (seqAtDrop >= 0 && lastSeq > seqAtDrop + 10) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  readerOk = false;
  ::shutdown(reader.fd(), SHUT_RDWR);
  readThread.join();
  std::printf(
      "[ measured ] stalled client dropped after %.0f ms; reader at seq %ld (drop at %ld); "
      "longest publish %.3f ms\n",
      dropMs, lastSeq.load(), seqAtDrop, maxPublishMs);
  EXPECT_GE(seqAtDrop, 0) << "the stalled client was never dropped";
  EXPECT_GT(lastSeq.load(), seqAtDrop + 10) << "the reading client stopped receiving";
  EXPECT_LT(maxPublishMs, 300.0) << "publish() waited as long as a blocked write";
}

TEST_F(HttpServer, StopIsPromptWithOpenConnections) {
  ServerOptions o = options();
  o.readTimeoutMs = o.idleTimeoutMs = 60000;
  o.writeTimeoutMs = 60000;
  startServer(o);
  Client idle(server->port()), halfRequest(server->port()), streaming(server->port(), 4096);
  idle.send(get("/hello"));
  EXPECT_EQ(idle.read().status, 200);
  halfRequest.send("GET /hello HTTP/1.1\r\nHo");
  streaming.send(get("/live"));
  auto f = std::make_shared<Frame>();
  f->jpeg.assign(8 << 20, 'j');  // more than the socket buffers: the write is waiting
  channel.publish(std::move(f));
  ASSERT_TRUE(connectionsReach(3, 3000));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto t0 = Clock::now();
  server->stop();
  const double ms = msSince(t0);
  std::printf("[ measured ] stop() with 3 open connections: %.1f ms\n", ms);
  EXPECT_LT(ms, 1000.0) << "stop() waited for a timeout (they are 60 s here)";
  EXPECT_EQ(server->connections(), 0u);
  EXPECT_TRUE(idle.closedByServer());
  server->stop();  // idempotent
}

TEST_F(HttpServer, BindFailureNamesAddressPortAndReason) {
  startServer();
  ServerOptions o = options();
  o.port = server->port();
  try {
    Server second(o);
    FAIL() << "a second server bound the same port";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("127.0.0.1:" + std::to_string(o.port)), std::string::npos) << what;
    EXPECT_NE(what.find("in use"), std::string::npos) << what;
  }
  o.token.clear();
  EXPECT_THROW(Server{o}, std::invalid_argument);
}

// ---- the frame channel ---------------------------------------------------------------------

TEST(FrameChannel, NextReturnsOnlyTheNewestFrameAndCloseWakesWaiters) {
  FrameChannel ch;
  EXPECT_EQ(ch.next(0, std::chrono::milliseconds(1)), nullptr);
  for (int i = 0; i < 3; ++i) {
    auto f = std::make_shared<Frame>();
    f->step = i;
    EXPECT_EQ(ch.publish(std::move(f)), i + 1);
  }
  const auto newest = ch.next(0, std::chrono::milliseconds(1));
  ASSERT_NE(newest, nullptr);
  EXPECT_EQ(newest->seq, 3);  // frames 1 and 2 were replaced, not queued
  EXPECT_EQ(newest->step, 2);
  EXPECT_EQ(ch.next(3, std::chrono::milliseconds(1)), nullptr);
  std::thread closer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ch.close();
  });
  const auto t0 = Clock::now();
  EXPECT_EQ(ch.next(3, std::chrono::milliseconds(10000)), nullptr);
  EXPECT_LT(msSince(t0), 5000.0);
  closer.join();
}

TEST_F(HttpServer, MjpegPartsCarryTheFramesHeaders) {
  startServer();
  auto f = std::make_shared<Frame>();
  f->jpeg = "JPEGDATA";
  f->t = 0.25;
  f->step = 7;
  channel.publish(std::move(f));
  Client c(server->port());
  c.send(get("/live"));
  while (c.buffer().find("JPEGDATA") == std::string::npos) ASSERT_TRUE(c.fill());
  const std::string& s = c.buffer();
  EXPECT_EQ(s.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << s;
  EXPECT_NE(s.find("Content-Type: multipart/x-mixed-replace; boundary=efgsimframe\r\n"),
            std::string::npos);
  EXPECT_NE(s.find("Cache-Control: no-store\r\n"), std::string::npos);
  EXPECT_NE(s.find("--efgsimframe\r\nContent-Type: image/jpeg\r\nContent-Length: 8\r\n"
                   "X-Efgsim-Seq: 1\r\nX-Efgsim-T: 0.25\r\nX-Efgsim-Step: 7\r\n\r\nJPEGDATA"),
            std::string::npos)
      << s;
}
