#pragma once
// A blocking TCP client on raw sockets for the tests and the benchmark of efgsim view's HTTP
// layer and API: what it sends is exactly the bytes given, and it reads responses as bytes (no
// HTTP library between). IPv4 loopback only.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cctype>
#include <stdexcept>
#include <string>
#include <string_view>

namespace efgsim::http {

struct Reply {
  int status = 0;  // 0: the connection closed (or timed out) before a whole response
  std::string head, body;
  std::string header(const std::string& lowerName) const {
    std::string h = head;
    for (char& c : h) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const std::size_t at = h.find("\r\n" + lowerName + ":");
    if (at == std::string::npos) return "";
    const std::size_t from = at + 3 + lowerName.size();
    std::string v = head.substr(from, head.find("\r\n", from) - from);
    while (!v.empty() && v.front() == ' ') v.erase(0, 1);
    return v;
  }
};

// A TCP client on raw sockets: what it sends is exactly the bytes given.
class Client {
 public:
  explicit Client(int port, int receiveBuffer = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (receiveBuffer > 0)
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receiveBuffer, sizeof receiveBuffer);
    timeval tv{10, 0};  // a test that waits this long has failed anyway
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
      throw std::runtime_error("test client: connect failed");
  }
  ~Client() { ::close(fd_); }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  bool send(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }
  void shutdownWrite() { ::shutdown(fd_, SHUT_WR); }
  int fd() const { return fd_; }

  // The next response on the connection (a Content-Length body), or status 0.
  Reply read() {
    Reply r;
    std::size_t end;
    while ((end = buf_.find("\r\n\r\n")) == std::string::npos)
      if (!fill()) return r;
    r.head = buf_.substr(0, end + 2);
    buf_.erase(0, end + 4);
    const std::string length = r.header("content-length");
    const std::size_t n = length.empty() ? 0 : std::stoul(length);
    while (buf_.size() < n)
      if (!fill()) return r;
    r.body = buf_.substr(0, n);
    buf_.erase(0, n);
    if (r.head.rfind("HTTP/1.1 ", 0) == 0) r.status = std::stoi(r.head.substr(9, 3));
    return r;
  }
  // Whether the server has closed the connection (reads what is left first).
  bool closedByServer() {
    while (fill()) {
    }
    return eof_;
  }
  std::string& buffer() { return buf_; }
  bool fill() {
    char chunk[65536];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n == 0) eof_ = true;
    if (n <= 0) return false;
    buf_.append(chunk, static_cast<std::size_t>(n));
    return true;
  }

 private:
  int fd_ = -1;
  std::string buf_;
  bool eof_ = false;
};

}  // namespace efgsim::http
