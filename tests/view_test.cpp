// efgsim view's API (tools/view/, docs/view.md) on a real session and server: commands and the
// panel's input reach the inspect session, whose results are checked against an inspect session
// of the same scene driven directly (the same steps give the same bits).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "tools/view/http_client.hpp"
#include "tools/inspect/session.hpp"
#include "tools/inspect/state_report.hpp"
#include "tools/view/driver_lease.hpp"
#include "tools/view/http_server.hpp"
#include "tools/view/view_loop.hpp"
#include "tools/view/view_routes.hpp"

namespace efgsim {
namespace {

using http::Client;
using http::Reply;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kToken = "feedc0de";
const std::string kScene = std::string(EFGSIM_SOURCE_DIR) + "/scenes/translational_joint.toml";

class ViewApi : public ::testing::Test {
 protected:
  void SetUp() override {
    ViewOptions o;
    o.scene = kScene;
    o.width = 960;
    o.height = 540;
    loop = std::make_unique<ViewLoop>(o, nullptr);
    http::ServerOptions so;
    so.token = kToken;
    so.writeTimeoutMs = 500;
    server = std::make_unique<http::Server>(so);
    addViewRoutes(*server, *loop, lease);
    server->start();
    thread = std::thread([this] { loop->run(); });
  }
  void TearDown() override {
    loop->stop();
    thread.join();
    server->stop();
  }

  // One request on its own connection, as `client`, with the token and the right Host.
  Reply request(const std::string& method, const std::string& path, const std::string& body = "",
                const std::string& client = "a", bool token = true) {
    Client c(server->port());
    std::string r = method + " " + path +
                    " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(server->port()) + "\r\n";
    if (token) r += std::string("x-efgsim-token: ") + kToken + "\r\n";
    r += "x-efgsim-client: " + client + "\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\nConnection: close\r\n\r\n" + body;
    c.send(r);
    return c.read();
  }
  json state() { return json::parse(request("GET", "/state").body); }
  json view() { return json::parse(request("GET", "/view").body); }
  // A panel widget's rectangle, from GET /view once two more frames have drawn the panel (the
  // one that handled the last action may have laid it out before the action changed it: a
  // label "Stop recording" for "Record" moves the buttons after it).
  json rect(const std::string& widget) {
    const long now = view()["frames"].get<long>();
    EXPECT_TRUE(eventually([&] {
      const json v = view();
      return v["frames"].get<long>() >= now + 2 && v["widgets"].contains(widget);
    })) << widget;
    return view()["widgets"][widget];
  }
  std::pair<double, double> centre(const std::string& widget) {
    const json w = rect(widget);
    return {0.5 * (w[0].get<double>() + w[2].get<double>()),
            0.5 * (w[1].get<double>() + w[3].get<double>())};
  }
  // Waits up to 5 s for pred().
  template <class P>
  bool eventually(P pred) {
    const auto t0 = Clock::now();
    while (!pred()) {
      if (Clock::now() - t0 > std::chrono::seconds(5)) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
  }
  static std::string events(const std::string& list) { return "{\"events\": [" + list + "]}"; }
  static std::string at(const char* type, double x, double y) {
    return "{\"type\": \"" + std::string(type) + "\", \"x\": " + std::to_string(x) +
           ", \"y\": " + std::to_string(y) + ", \"button\": 0}";
  }

  DriverLease lease;
  std::unique_ptr<ViewLoop> loop;
  std::unique_ptr<http::Server> server;
  std::thread thread;
};

// The state after the same commands in an inspect session driven directly.
std::string reference(const std::vector<std::string>& sets, long steps) {
  InspectSession s(kScene, sets, nullptr);
  s.step(steps);
  return stateJson(s);
}

}  // namespace

TEST_F(ViewApi, StepTenThroughTheApiAdvancesTByTenSteps) {
  const Reply r = request("POST", "/command", "step 10");
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_NE(r.body.find("step 10"), std::string::npos) << r.body;
  const json s = state();
  EXPECT_EQ(s["step"].get<long>(), 10);
  EXPECT_NEAR(s["t"].get<double>(), 10 * 1e-3, 1e-15);  // the scene's dt = 1e-3
  EXPECT_EQ(request("GET", "/state").body, reference({}, 10));
}

TEST_F(ViewApi, SetThroughTheApiChangesTheLoad) {
  const Reply r = request("POST", "/command", "set load.torque.moment 70");
  ASSERT_EQ(r.status, 200) << r.body;
  ASSERT_EQ(request("POST", "/command", "step 50").status, 200);
  const std::string got = request("GET", "/state").body;
  EXPECT_EQ(got, reference({"load.torque.moment=70"}, 50));
  EXPECT_NE(got, reference({}, 50));  // the load made a difference
  EXPECT_EQ(view()["sets"], json::array({"load.torque.moment=70"}));
}

TEST_F(ViewApi, BadCommandReturnsItsInspectError) {
  const Reply r = request("POST", "/command", "stp 3");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("unknown command 'stp' (did you mean 'step'?)"), std::string::npos)
      << r.body;
  const Reply u = request("POST", "/command", "until 99");
  EXPECT_EQ(u.status, 400);
  EXPECT_NE(u.body.find("beyond t_end"), std::string::npos) << u.body;
  EXPECT_EQ(request("POST", "/command", "step\nstep").status, 400);  // one line only
  EXPECT_EQ(state()["step"].get<long>(), 0);
}

TEST_F(ViewApi, EveryRouteNeedsTheToken) {
  for (const char* path : {"/", "/state", "/view", "/frame.png", "/stream.mjpg"})
    EXPECT_EQ(request("GET", path, "", "a", false).status, 403) << path;
  EXPECT_EQ(request("POST", "/command", "step 1", "a", false).status, 403);
  EXPECT_EQ(state()["step"].get<long>(), 0);
}

TEST_F(ViewApi, OneClientDrivesTheOthersWatch) {
  EXPECT_EQ(request("POST", "/command", "step 1", "driver").status, 200);
  const Reply other = request("POST", "/command", "step 1", "watcher");
  EXPECT_EQ(other.status, 409) << other.body;
  EXPECT_EQ(request("POST", "/input", events(at("move", 1, 1)), "watcher").status, 409);
  EXPECT_EQ(request("GET", "/state", "", "watcher").status, 200);
  EXPECT_EQ(state()["step"].get<long>(), 1);
}

TEST_F(ViewApi, ClickOnThePanelsStepButtonAdvancesOneStep) {
  const auto [x, y] = centre("step");
  const Reply r = request("POST", "/input",
                          events(at("move", x, y) + "," + at("down", x, y) + "," + at("up", x, y)));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(eventually([&] { return state()["step"].get<long>() == 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(state()["step"].get<long>(), 1);  // one click, one step
}

TEST_F(ViewApi, DraggingTheTorqueSliderSetsTheMoment) {
  const json w = rect("slider:load.torque.moment");
  const double y = 0.5 * (w[1].get<double>() + w[3].get<double>());
  const double x0 = w[0].get<double>() + 0.5 * (w[2].get<double>() - w[0].get<double>());
  const double x1 = w[0].get<double>() + 0.9 * (w[2].get<double>() - w[0].get<double>());
  ASSERT_EQ(request("POST", "/input",
                    events(at("move", x0, y) + "," + at("down", x0, y) + "," + at("move", x1, y) +
                           "," + at("up", x1, y)))
                .status,
            200);
  ASSERT_TRUE(eventually([&] { return !view()["sets"].empty(); }));
  const std::string set = view()["sets"][0];
  ASSERT_EQ(set.rfind("load.torque.moment=", 0), 0u) << set;
  const double moment = std::stod(set.substr(set.find('=') + 1));
  EXPECT_GT(moment, 62.935);  // dragged right, towards twice the first value
  EXPECT_LE(moment, 2 * 62.935);
}

TEST_F(ViewApi, MalformedInputIsRefusedAndTheSessionGoesOn) {
  for (const char* body : {"{bad", "{\"events\": 3}", "{\"events\": [{\"type\": \"warp\"}]}",
                           "{\"events\": [{\"type\": \"move\", \"x\": 1e9, \"y\": 0}]}"}) {
    const Reply r = request("POST", "/input", body);
    EXPECT_EQ(r.status, 400) << body << ": " << r.body;
  }
  EXPECT_EQ(request("POST", "/command", "step 2").status, 200);
  EXPECT_EQ(state()["step"].get<long>(), 2);
}

TEST_F(ViewApi, TheStreamShowsTheStepItDraws) {
  ASSERT_EQ(request("POST", "/command", "step 10").status, 200);
  Client c(server->port());
  c.send("GET /stream.mjpg?token=" + std::string(kToken) +
         " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(server->port()) + "\r\n\r\n");
  EXPECT_TRUE(eventually([&] {
    c.fill();
    return c.buffer().find("X-Efgsim-Step: 10\r\n") != std::string::npos;
  }));
  EXPECT_NE(c.buffer().find("Content-Type: image/jpeg"), std::string::npos);
}

TEST_F(ViewApi, PanelSnapshotRecordSaveAndLoadGiveTheirDownloads) {
  auto click = [&](const std::string& widget) {
    const auto [x, y] = centre(widget);
    ASSERT_EQ(request("POST", "/input",
                      events(at("move", x, y) + "," + at("down", x, y) + "," + at("up", x, y)))
                  .status,
              200);
  };
  EXPECT_EQ(request("GET", "/download/snapshot.png").status, 404);  // nothing made yet
  click("snapshot");
  ASSERT_TRUE(eventually([&] { return request("GET", "/download/snapshot.png").status == 200; }));
  EXPECT_EQ(request("GET", "/download/snapshot.png").body.substr(1, 3), "PNG");
  // Record a second of frames: an MP4 (ISO base media: "ftyp" at byte 4).
  click("record");
  ASSERT_TRUE(eventually([&] { return view()["recording"].get<bool>(); }));
  std::this_thread::sleep_for(std::chrono::seconds(1));
  click("record");
  ASSERT_TRUE(eventually([&] { return request("GET", "/download/recording.mp4").status == 200; }));
  const std::string movie = request("GET", "/download/recording.mp4").body;
  EXPECT_EQ(movie.substr(4, 4), "ftyp");
  // Save at step 3, go on to step 8, Load: back at step 3, the same state.
  ASSERT_EQ(request("POST", "/command", "step 3").status, 200);
  const std::string saved = request("GET", "/state").body;
  click("save");
  ASSERT_TRUE(
      eventually([&] { return request("GET", "/download/checkpoint.json").status == 200; }));
  EXPECT_TRUE(json::accept(request("GET", "/download/checkpoint.json").body));
  ASSERT_EQ(request("POST", "/command", "step 5").status, 200);
  click("load");
  ASSERT_TRUE(eventually([&] { return state()["step"].get<long>() == 3; })) << view().dump();
  EXPECT_EQ(request("GET", "/state").body, saved);
}

TEST_F(ViewApi, FramePngIsTheCurrentFrame) {
  const Reply r = request("GET", "/frame.png");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.header("content-type"), "image/png");
  EXPECT_EQ(r.body.substr(1, 3), "PNG");
}

}  // namespace efgsim
