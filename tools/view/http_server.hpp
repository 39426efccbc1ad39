// A small HTTP/1.1 server on POSIX sockets for `efgsim view`: exact-path routes, streamed
// responses, a gate (token, Host, Origin) before every route. It knows nothing of the
// simulation. Everything that reaches it is hostile: requests are bounded (Limits), every
// wait has a timeout, a slow or vanished client only loses its own connection, SIGPIPE is
// never raised (MSG_NOSIGNAL). docs/view.md, "HTTP layer".
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "tools/view/http_request.hpp"

namespace efgsim::http {

struct Response {
  int status = 200;
  std::string contentType = "text/plain; charset=utf-8";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // extra; no CR, LF or NUL (else 500)
};

// A streamed response (multipart/x-mixed-replace for MJPEG). write() sends bytes, waiting at
// most the server's writeTimeoutMs, and returns false once the client is gone or too slow (the
// connection is then closed when the handler returns).
class Stream {
 public:
  virtual ~Stream() = default;
  virtual bool write(std::string_view bytes) = 0;
  virtual bool stopping() const = 0;  // the server stops or the client has gone
};

using Handler = std::function<Response(const Request&)>;
using StreamHandler = std::function<void(const Request&, Stream&)>;  // sends its own head

struct ServerOptions {
  std::string bind = "127.0.0.1";  // a numeric IPv4 or IPv6 address
  int port = 0;                    // 0: any free port
  std::string token;  // required on every request (?token= or x-efgsim-token); may not be empty
  std::size_t maxConnections = 32;  // beyond: 503 and close
  int readTimeoutMs = 10000;        // from a request's first byte to its last [ms]
  int writeTimeoutMs = 2000;        // one response or one Stream::write [ms]
  int idleTimeoutMs = 15000;        // a kept-alive connection between requests [ms]
  Limits limits;
};

// The head of a streamed response: status line, the given Content-Type, the headers every
// response carries (Cache-Control: no-store, nosniff, no-referrer) and Connection: close.
std::string streamHead(std::string_view contentType, int status = 200);

// The standard reason phrase of a status ("Not Found"), "Unknown" for others.
std::string_view reasonPhrase(int status);

// Whether two strings are equal, in a time that depends only on expected.size().
bool constantTimeEquals(std::string_view expected, std::string_view given);

class Server {
 public:
  // Binds and listens; throws std::runtime_error naming the address, the port and errno's text,
  // std::invalid_argument for an empty token or a bind that is not a numeric address.
  explicit Server(ServerOptions o);
  ~Server();  // stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  int port() const;  // the bound port
  // Routes are set before start(). Paths are exact (after percent-decoding, without the query).
  void route(std::string method, std::string path, Handler h);
  void stream(std::string path, StreamHandler h);  // GET only
  void start();  // the accept thread; each connection runs in its own thread (joined on stop)
  // Closes the listener and every connection (shut down: no timeout is waited for) and joins
  // every thread; idempotent. A handler still running is waited for.
  void stop();
  std::size_t connections() const;  // open connections now

 private:
  struct Connection;
  class SocketStream;
  void acceptLoop();
  void serveConnection(Connection& c);
  bool serveOne(Connection& c, const Request& req, bool& keep);
  Response dispatch(const Request& req, const StreamHandler** streamOut);
  std::string gate(const Request& req) const;  // empty: allowed; else why refused
  bool sendAll(int fd, std::string_view bytes, int timeoutMs) const;
  void reapFinished();

  ServerOptions opt_;
  int listenFd_ = -1;
  int wakeRead_ = -1, wakeWrite_ = -1;  // written once by stop(): every poll wakes
  int port_ = 0;
  std::vector<std::string> hosts_;  // accepted Host values (lower case)
  std::map<std::string, std::map<std::string, Handler>> routes_;  // path -> method -> handler
  std::map<std::string, StreamHandler> streams_;
  std::atomic<bool> stopping_{false};
  std::atomic<std::size_t> open_{0};
  std::thread acceptThread_;
  mutable std::mutex mutex_;  // connections_ and each Connection's fd
  std::list<std::unique_ptr<Connection>> connections_;
  bool started_ = false, stopped_ = false;
};

}  // namespace efgsim::http
