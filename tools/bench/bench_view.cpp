// efgsim view's measured targets (issue 15, docs/results/performance.md "efgsim view"), on the
// translational joint at 1280x720, the session and server in this process exactly as the
// command builds them, and clients on loopback sockets:
//   1. one browser-like client (it decodes every JPEG, as a browser does) while the scene plays
//      at 1x: frames/s received and simulated time per wall second (target >= 30 frames/s);
//   2. input-to-frame latency: a click on the panel's Step (POST /input) to the first stream part
//      whose X-Efgsim-Step shows the new step (target < 100 ms);
//   3. ten watching clients beside the driver while it plays: each watcher's frames/s (target
//      >= 10) and the driver's rate against phase 1 (target: drops by less than a third).
// Usage: efgsim_bench_view [SECONDS per phase, default 5] [FPS, the view's --fps, default 30]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <turbojpeg.h>
#include <vector>

#include "render/gl_context.hpp"
#include "tools/view/driver_lease.hpp"
#include "tools/view/http_client.hpp"
#include "tools/view/http_server.hpp"
#include "tools/view/view_loop.hpp"
#include "tools/view/view_routes.hpp"

namespace {

using namespace efgsim;
using Clock = std::chrono::steady_clock;
constexpr const char* kToken = "bench";

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Part {
  long step = -1;
  double t = 0;
  std::string jpeg;
};

// A stream reader: the parts of /stream.mjpg, one by one.
class StreamReader {
 public:
  explicit StreamReader(int port) : c_(port) {
    c_.send(fmt::format("GET /stream.mjpg?token={} HTTP/1.1\r\nHost: 127.0.0.1:{}\r\n\r\n", kToken,
                        port));
  }
  bool next(Part& p) {
    std::string& b = c_.buffer();
    for (;;) {
      const auto type = b.find("Content-Type: image/jpeg");
      const auto end = type == std::string::npos ? type : b.find("\r\n\r\n", type);
      if (end != std::string::npos) {
        const std::string head = b.substr(type, end - type);
        const std::size_t n = std::stoul(field(head, "Content-Length: "));
        while (b.size() < end + 4 + n)
          if (!c_.fill()) return false;
        p.step = std::stol(field(head, "X-Efgsim-Step: "));
        p.t = std::stod(field(head, "X-Efgsim-T: "));
        p.jpeg = b.substr(end + 4, n);
        b.erase(0, end + 4 + n);
        return true;
      }
      if (!c_.fill()) return false;
    }
  }

 private:
  static std::string field(const std::string& head, const std::string& name) {
    const auto at = head.find(name);
    if (at == std::string::npos) throw std::runtime_error("stream part without " + name);
    return head.substr(at + name.size(), head.find("\r\n", at) - at - name.size());
  }
  http::Client c_;
};

struct Rig {
  explicit Rig(double fps) {
    ViewOptions o;
    o.fps = fps;
    o.scene = std::string(EFGSIM_SOURCE_DIR) + "/scenes/translational_joint.toml";
    o.sets = {"solver.t_end=1000"};  // plays through every phase (the scene ends at t = 3)
    loop = std::make_unique<ViewLoop>(o, nullptr);
    http::ServerOptions so;
    so.token = kToken;
    server = std::make_unique<http::Server>(so);
    addViewRoutes(*server, *loop, lease);
    server->start();
    thread = std::thread([this] { loop->run(); });
  }
  ~Rig() {
    loop->stop();
    thread.join();
    server->stop();
  }
  http::Reply request(const std::string& method, const std::string& path,
                      const std::string& body = "") {
    http::Client c(server->port());
    c.send(
        fmt::format("{} {} HTTP/1.1\r\nHost: 127.0.0.1:{}\r\nx-efgsim-token: {}\r\n"
                    "x-efgsim-client: bench\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{}",
                    method, path, server->port(), kToken, body.size(), body));
    return c.read();
  }
  nlohmann::json view() { return nlohmann::json::parse(request("GET", "/view").body); }
  // A click at the centre of a panel widget.
  void click(const std::string& widget) {
    nlohmann::json w;
    for (int k = 0; k < 200 && !(w = view()["widgets"][widget]).is_array(); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const double x = 0.5 * (w[0].get<double>() + w[2].get<double>());
    const double y = 0.5 * (w[1].get<double>() + w[3].get<double>());
    const std::string at = fmt::format("\"x\": {}, \"y\": {}, \"button\": 0", x, y);
    request("POST", "/input",
            fmt::format("{{\"events\": [{{\"type\": \"move\", {0}}}, {{\"type\": \"down\", {0}}}, "
                        "{{\"type\": \"up\", {0}}}]}}",
                        at));
  }
  void play(bool on) {
    if (view()["playing"].get<bool>() != on) click("play");
    for (int k = 0; k < 200 && view()["playing"].get<bool>() != on; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  DriverLease lease;
  std::unique_ptr<ViewLoop> loop;
  std::unique_ptr<http::Server> server;
  std::thread thread;
};

struct Rate {
  double fps = 0, simPerWall = 0;
};

// Reads the stream for `seconds`; decodes every frame (as a browser would) when `decode`.
Rate readFor(int port, double seconds, bool decode) {
  StreamReader s(port);
  tjhandle tj = decode ? tjInitDecompress() : nullptr;
  std::vector<unsigned char> pixels(1280 * 720 * 4);
  Part p;
  if (!s.next(p)) return {};
  const double t0sim = p.t;
  const auto t0 = Clock::now();
  long frames = 0;
  while (since(t0) < seconds && s.next(p)) {
    ++frames;
    if (tj)
      tjDecompress2(tj, reinterpret_cast<const unsigned char*>(p.jpeg.data()), p.jpeg.size(),
                    pixels.data(), 1280, 0, 720, TJPF_RGBA, TJFLAG_FASTDCT);
  }
  const double wall = since(t0);
  if (tj) tjDestroy(tj);
  return {static_cast<double>(frames) / wall, (p.t - t0sim) / wall};
}

}  // namespace

int main(int argc, char** argv) {
  efgsim::render::preferInlineRasterizer();  // as efgsim does, before any thread
  const double seconds = argc > 1 ? std::atof(argv[1]) : 5.0;
  if (!(seconds >= 1.0 && seconds <= 600.0)) {
    std::fprintf(stderr, "usage: efgsim_bench_view [SECONDS per phase, 1 to 600]\n");
    return 2;
  }
  const double fps = argc > 2 ? std::atof(argv[2]) : 30.0;
  if (!(fps >= 1.0 && fps <= 120.0)) {
    std::fprintf(stderr, "efgsim_bench_view: FPS must be 1 to 120\n");
    return 2;
  }
  Rig rig(fps);
  const int port = rig.server->port();
  std::printf("efgsim view, translational joint at 1280x720, --fps %g, %g s per phase\n", fps,
              seconds);

  // 1. One browser-like client while it plays at 1x.
  rig.play(true);
  const Rate one = readFor(port, seconds, true);
  std::printf(
      "one client (decoding)   %6.1f frames/s, %.3f simulated s per wall s (target >= 30 "
      "frames/s)\n",
      one.fps, one.simPerWall);

  // 2. Click on Step to the frame that shows the new step.
  rig.play(false);
  rig.request("POST", "/command", "reset");
  std::vector<double> ms;
  {
    StreamReader s(port);
    Part p;
    for (int trial = 0; trial < 30; ++trial) {
      std::this_thread::sleep_for(std::chrono::milliseconds(60));
      const long before = nlohmann::json::parse(rig.request("GET", "/state").body)["step"];
      const auto t0 = Clock::now();
      rig.click("step");
      while (s.next(p) && p.step <= before) {
      }
      ms.push_back(1e3 * since(t0));
    }
  }
  std::sort(ms.begin(), ms.end());
  std::printf(
      "click on Step to frame  median %.1f ms, 90th %.1f ms, max %.1f ms over %zu clicks "
      "(target < 100 ms)\n",
      ms[ms.size() / 2], ms[ms.size() * 9 / 10], ms.back(), ms.size());

  // 3. Ten watchers beside the driver, playing.
  rig.play(true);
  std::vector<Rate> watchers(10);
  Rate driver;
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < watchers.size(); ++k)
    threads.emplace_back([&, k] { watchers[k] = readFor(port, seconds, false); });
  threads.emplace_back([&] { driver = readFor(port, seconds, true); });
  for (auto& t : threads) t.join();
  double lo = 1e9, hi = 0;
  for (const Rate& w : watchers) {
    lo = std::min(lo, w.fps);
    hi = std::max(hi, w.fps);
  }
  std::printf("10 watchers             %.1f to %.1f frames/s each (target >= 10)\n", lo, hi);
  std::printf("driver beside them      %6.1f frames/s, %.0f %% of alone (target: drop < 1/3)\n",
              driver.fps, 100.0 * driver.fps / one.fps);
  rig.play(false);
  return 0;
}
