// The server: one accept thread, one thread per connection, poll() with a deadline before every
// read and write, and a pipe that stop() writes once so that every poll wakes at once.
#include "tools/view/http_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace efgsim::http {

namespace {

using Clock = std::chrono::steady_clock;

int msLeft(Clock::time_point deadline) {
  const auto left =
      std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return left <= 0 ? 0 : static_cast<int>(std::min<long long>(left, 1 << 30));
}

std::string lowered(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

std::string errnoText(int e) {
  return std::generic_category().message(e);
}

Response plain(int status, std::string_view why) {
  Response r;
  r.status = status;
  r.body = std::to_string(status) + " " + std::string(reasonPhrase(status));
  if (!why.empty()) r.body += ": " + std::string(why);
  r.body += "\n";
  return r;
}

bool headerSafe(std::string_view s) {
  for (char c : s)
    if (c == '\r' || c == '\n' || c == '\0') return false;
  return true;
}

constexpr std::string_view kCommonHeaders =
    "Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nReferrer-Policy: "
    "no-referrer\r\n";

// The whole response: status line, headers (Content-Length always), body.
std::string serialize(Response r, bool keepAlive) {
  bool safe = headerSafe(r.contentType);
  for (const auto& [name, value] : r.headers) safe = safe && headerSafe(name) && headerSafe(value);
  if (!safe || r.status < 100 || r.status > 599)
    r = plain(500, "the handler's response has a malformed header or status");
  std::string out =
      "HTTP/1.1 " + std::to_string(r.status) + " " + std::string(reasonPhrase(r.status)) + "\r\n";
  out += "Content-Type: " + r.contentType + "\r\n";
  out += "Content-Length: " + std::to_string(r.body.size()) + "\r\n";
  out += kCommonHeaders;
  out += keepAlive ? "Connection: keep-alive\r\n" : "Connection: close\r\n";
  for (const auto& [name, value] : r.headers) out += name + ": " + value + "\r\n";
  out += "\r\n";
  out += r.body;
  return out;
}

// After an error response: stop sending, then read and discard what the client is still
// sending (at most 256 KiB or 500 ms), so that closing with unread data, which resets the
// connection, does not destroy the response before the client has read it.
void lingerClose(int fd) {
  ::shutdown(fd, SHUT_WR);
  const auto deadline = Clock::now() + std::chrono::milliseconds(500);
  char sink[16384];
  for (std::size_t total = 0; total < (256u << 10);) {
    pollfd p{fd, POLLIN, 0};
    const int left = msLeft(deadline);
    if (left == 0 || ::poll(&p, 1, left) <= 0) return;
    const ssize_t n = ::recv(fd, sink, sizeof sink, 0);
    if (n <= 0) return;
    total += static_cast<std::size_t>(n);
  }
}

}  // namespace

std::string_view reasonPhrase(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 204:
      return "No Content";
    case 400:
      return "Bad Request";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 409:
      return "Conflict";
    case 411:
      return "Length Required";
    case 413:
      return "Content Too Large";
    case 414:
      return "URI Too Long";
    case 415:
      return "Unsupported Media Type";
    case 422:
      return "Unprocessable Content";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 501:
      return "Not Implemented";
    case 503:
      return "Service Unavailable";
    case 505:
      return "HTTP Version Not Supported";
    default:
      return "Unknown";
  }
}

std::string streamHead(std::string_view contentType, int status) {
  std::string out =
      "HTTP/1.1 " + std::to_string(status) + " " + std::string(reasonPhrase(status)) + "\r\n";
  out += "Content-Type: " + std::string(contentType) + "\r\n";
  out += kCommonHeaders;
  out += "Connection: close\r\n\r\n";
  return out;
}

bool constantTimeEquals(std::string_view expected, std::string_view given) {
  // Every byte of `expected` is compared with some byte of `given` (cycled), so the time does not
  // depend on where they differ nor on given's length; a length difference is one more bit.
  volatile unsigned char diff = expected.size() == given.size() ? 0 : 1;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const unsigned char g = given.empty() ? 0 : static_cast<unsigned char>(given[i % given.size()]);
    diff = static_cast<unsigned char>(diff | (static_cast<unsigned char>(expected[i]) ^ g));
  }
  return diff == 0 && !expected.empty();
}

struct Server::Connection {
  int fd = -1;  // closed and set to -1 by its thread, under Server::mutex_
  std::thread thread;
  std::atomic<bool> done{false};
};

class Server::SocketStream : public Stream {
 public:
  SocketStream(const Server& s, int fd) : server_(s), fd_(fd) {}
  bool write(std::string_view bytes) override {
    if (ok_) ok_ = server_.sendAll(fd_, bytes, server_.opt_.writeTimeoutMs);
    written_ = written_ || ok_;
    return ok_;
  }
  bool stopping() const override {
    if (!ok_ || server_.stopping_) return true;
    pollfd p{fd_, POLLRDHUP, 0};  // the client's FIN, or an error: it has gone
    return ::poll(&p, 1, 0) > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR | POLLNVAL));
  }
  bool written() const { return written_; }

 private:
  const Server& server_;
  int fd_;
  bool ok_ = true, written_ = false;
};

Server::Server(ServerOptions o) : opt_(std::move(o)) {
  if (opt_.token.empty()) throw std::invalid_argument("http: the server needs a token");
  if (opt_.port < 0 || opt_.port > 65535)
    throw std::invalid_argument("http: port " + std::to_string(opt_.port) + " out of range");
  sockaddr_storage addr{};
  socklen_t len = 0;
  auto* v4 = reinterpret_cast<sockaddr_in*>(&addr);
  auto* v6 = reinterpret_cast<sockaddr_in6*>(&addr);
  const bool isV4 = ::inet_pton(AF_INET, opt_.bind.c_str(), &v4->sin_addr) == 1;
  if (isV4) {
    v4->sin_family = AF_INET;
    v4->sin_port = htons(static_cast<std::uint16_t>(opt_.port));
    len = sizeof(sockaddr_in);
  } else if (::inet_pton(AF_INET6, opt_.bind.c_str(), &v6->sin6_addr) == 1) {
    v6->sin6_family = AF_INET6;
    v6->sin6_port = htons(static_cast<std::uint16_t>(opt_.port));
    len = sizeof(sockaddr_in6);
  } else {
    throw std::invalid_argument("http: bind address '" + opt_.bind +
                                "' is not a numeric IPv4 or IPv6 address");
  }
  const std::string where =
      (isV4 ? opt_.bind : "[" + opt_.bind + "]") + ":" + std::to_string(opt_.port);
  listenFd_ = ::socket(addr.ss_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (listenFd_ < 0)
    throw std::runtime_error("http: cannot open a socket for " + where + ": " + errnoText(errno));
  const int one = 1;
  ::setsockopt(listenFd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (!isV4) ::setsockopt(listenFd_, IPPROTO_IPV6, IPV6_V6ONLY, &one, sizeof one);
  if (::bind(listenFd_, reinterpret_cast<sockaddr*>(&addr), len) != 0 ||
      ::listen(listenFd_, 64) != 0) {
    const int e = errno;
    ::close(listenFd_);
    throw std::runtime_error("http: cannot listen on " + where + ": " + errnoText(e));
  }
  ::getsockname(listenFd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(isV4 ? v4->sin_port : v6->sin6_port);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC | O_NONBLOCK) != 0) {
    const int e = errno;
    ::close(listenFd_);
    throw std::runtime_error("http: cannot create a pipe: " + errnoText(e));
  }
  wakeRead_ = fds[0];
  wakeWrite_ = fds[1];
  // The Host values that name this server (RFC 9110 7.2); anything else may be DNS rebinding.
  char text[INET6_ADDRSTRLEN] = {};
  ::inet_ntop(addr.ss_family, isV4 ? static_cast<void*>(&v4->sin_addr) : &v6->sin6_addr, text,
              sizeof text);
  const std::string p = ":" + std::to_string(port_);
  for (const std::string& a : {lowered(opt_.bind), lowered(text)})
    hosts_.push_back(isV4 ? a + p : "[" + a + "]" + p);
  if (isV4 && std::string(text) == "127.0.0.1") hosts_.push_back("localhost" + p);
}

Server::~Server() {
  stop();
}

int Server::port() const {
  return port_;
}

std::size_t Server::connections() const {
  return open_.load();
}

void Server::route(std::string method, std::string path, Handler h) {
  routes_[std::move(path)][std::move(method)] = std::move(h);
}

void Server::stream(std::string path, StreamHandler h) {
  streams_[std::move(path)] = std::move(h);
}

void Server::start() {
  std::lock_guard lock(mutex_);
  if (started_ || stopped_) return;
  started_ = true;
  acceptThread_ = std::thread([this] { acceptLoop(); });
}

void Server::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopped_) return;
    stopped_ = true;
  }
  stopping_ = true;
  [[maybe_unused]] const ssize_t w = ::write(wakeWrite_, "x", 1);
  if (acceptThread_.joinable()) acceptThread_.join();
  {
    std::lock_guard lock(mutex_);
    for (auto& c : connections_)
      if (c->fd >= 0) ::shutdown(c->fd, SHUT_RDWR);
  }
  // The accept thread has ended: nothing adds to or removes from connections_ any more.
  for (auto& c : connections_)
    if (c->thread.joinable()) c->thread.join();
  connections_.clear();
  ::close(listenFd_);
  ::close(wakeRead_);
  ::close(wakeWrite_);
  listenFd_ = wakeRead_ = wakeWrite_ = -1;
}

void Server::reapFinished() {
  std::list<std::unique_ptr<Connection>> finished;
  {
    std::lock_guard lock(mutex_);
    for (auto it = connections_.begin(); it != connections_.end();) {
      auto next = std::next(it);
      if ((*it)->done) finished.splice(finished.end(), connections_, it);
      it = next;
    }
  }
  for (auto& c : finished) c->thread.join();
}

void Server::acceptLoop() {
  while (!stopping_) {
    pollfd p[2] = {{listenFd_, POLLIN, 0}, {wakeRead_, POLLIN, 0}};
    const int n = ::poll(p, 2, 1000);
    reapFinished();
    if (stopping_) break;
    if (n <= 0 || !(p[0].revents & POLLIN)) continue;
    const int fd = ::accept4(listenFd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));  // let connections end
      continue;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    if (open_ >= opt_.maxConnections) {
      const std::string busy = serialize(plain(503, "too many connections"), false);
      [[maybe_unused]] const ssize_t s =
          ::send(fd, busy.data(), busy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      ::shutdown(fd, SHUT_WR);
      // What has already arrived (at most 64 KiB) is read, so that close() sends a FIN, not a
      // reset that could destroy the 503 before the client reads it.
      char sink[4096];
      for (int i = 0; i < 16 && ::recv(fd, sink, sizeof sink, MSG_DONTWAIT) > 0; ++i) {
      }
      ::close(fd);
      continue;
    }
    auto c = std::make_unique<Connection>();
    c->fd = fd;
    Connection* raw = c.get();
    std::lock_guard lock(mutex_);
    ++open_;
    try {
      raw->thread = std::thread([this, raw] { serveConnection(*raw); });
      connections_.push_back(std::move(c));
    } catch (const std::system_error&) {  // no thread: refuse the connection
      --open_;
      ::close(fd);
    }
  }
}

bool Server::sendAll(int fd, std::string_view bytes, int timeoutMs) const {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeoutMs);
  while (!bytes.empty()) {
    const ssize_t n = ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      bytes.remove_prefix(static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return false;
    const int left = msLeft(deadline);
    if (left == 0 || stopping_) return false;
    pollfd p[2] = {{fd, POLLOUT, 0}, {wakeRead_, POLLIN, 0}};
    if (::poll(p, 2, left) < 0 && errno != EINTR) return false;
    if (stopping_ || (p[0].revents & (POLLERR | POLLHUP | POLLNVAL))) return false;
  }
  return true;
}

// Reads requests and answers them in order until the client closes, an error, a timeout or stop.
void Server::serveConnection(Connection& c) {
  std::string buf;
  std::size_t needed = 0;  // the parser's: nothing to gain from parsing before this size
  bool parseNow = false, inRequest = false, keep = true;
  auto requestStart = Clock::now();
  char chunk[16384];
  while (keep && !stopping_) {
    if (parseNow) {
      Request req;
      const ParseResult r = parseRequest(buf, req, opt_.limits);
      if (r.status == Parse::Bad) {
        sendAll(c.fd, serialize(plain(r.httpStatus, r.reason), false), opt_.writeTimeoutMs);
        lingerClose(c.fd);
        break;
      }
      if (r.status == Parse::Complete) {
        buf.erase(0, r.consumed);
        if (!serveOne(c, req, keep)) break;
        parseNow = inRequest = !buf.empty();
        needed = 0;
        requestStart = Clock::now();
        continue;
      }
      needed = r.needed;
      parseNow = false;
    }
    const int timeout = inRequest
                            ? msLeft(requestStart + std::chrono::milliseconds(opt_.readTimeoutMs))
                            : opt_.idleTimeoutMs;
    pollfd p[2] = {{c.fd, POLLIN, 0}, {wakeRead_, POLLIN, 0}};
    const int n = timeout == 0 ? 0 : ::poll(p, 2, timeout);
    if (stopping_) break;
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (inRequest) sendAll(c.fd, serialize(plain(408, ""), false), opt_.writeTimeoutMs);
      break;
    }
    const ssize_t got = ::recv(c.fd, chunk, sizeof chunk, 0);
    if (got == 0) break;
    if (got < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) continue;
      break;
    }
    if (!inRequest) requestStart = Clock::now();
    inRequest = true;
    const std::string_view fresh(chunk, static_cast<std::size_t>(got));
    buf += fresh;
    parseNow = fresh.find('\n') != std::string_view::npos || buf.size() >= needed;
  }
  std::lock_guard lock(mutex_);
  ::close(c.fd);
  c.fd = -1;
  --open_;
  c.done = true;
}

// One complete request: the gate, the route, the response. false: close the connection.
bool Server::serveOne(Connection& c, const Request& req, bool& keep) {
  const StreamHandler* handler = nullptr;
  const Response resp = dispatch(req, &handler);
  if (handler) {
    SocketStream out(*this, c.fd);
    try {
      (*handler)(req, out);
    } catch (const std::exception& e) {
      if (!out.written()) out.write(serialize(plain(500, e.what()), false));
    } catch (...) {
      if (!out.written()) out.write(serialize(plain(500, ""), false));
    }
    keep = false;
    return false;
  }
  keep = req.keepAlive() && !stopping_;
  if (!sendAll(c.fd, serialize(resp, keep), opt_.writeTimeoutMs)) keep = false;
  return keep;
}

Response Server::dispatch(const Request& req, const StreamHandler** streamOut) {
  if (const std::string why = gate(req); !why.empty()) return plain(403, why);
  if (const auto s = streams_.find(req.path); s != streams_.end()) {
    if (req.method == "GET") {
      *streamOut = &s->second;
      return {};
    }
    Response r = plain(405, "");
    r.headers.emplace_back("Allow", "GET");
    return r;
  }
  const auto route = routes_.find(req.path);
  if (route == routes_.end()) return plain(404, "");
  const auto handler = route->second.find(req.method);
  if (handler == route->second.end()) {
    Response r = plain(405, "");
    std::string allow;
    for (const auto& [method, h] : route->second) allow += (allow.empty() ? "" : ", ") + method;
    r.headers.emplace_back("Allow", allow);
    return r;
  }
  try {
    return handler->second(req);
  } catch (const std::exception& e) {
    return plain(500, e.what());
  } catch (...) {
    return plain(500, "");
  }
}

// The token (constant time), then Host (DNS rebinding), then Origin (another site's page).
std::string Server::gate(const Request& req) const {
  const std::string* token = req.param("token");
  if (!token) token = req.header("x-efgsim-token");
  if (!token) return "token required";
  if (!constantTimeEquals(opt_.token, *token)) return "wrong token";
  const std::string* host = req.header("host");
  const auto accepted = [this](std::string_view h) {
    for (const std::string& a : hosts_)
      if (a == h) return true;
    return false;
  };
  if (!host || !accepted(lowered(*host))) return "wrong Host";
  if (const std::string* origin = req.header("origin")) {
    const std::string o = lowered(*origin);
    if (o.rfind("http://", 0) != 0 || !accepted(std::string_view(o).substr(7)))
      return "foreign Origin";
  }
  return {};
}

}  // namespace efgsim::http
