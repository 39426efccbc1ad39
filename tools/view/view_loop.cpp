#include "tools/view/view_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <future>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

#include "engine/number_text.hpp"
#include "engine/snapshot.hpp"
#include "render/image_output.hpp"
#include "render/offscreen_gl.hpp"
#include "render/overlay.hpp"
#include "render/painter.hpp"
#include "tools/common/exit_status.hpp"
#include "tools/inspect/session.hpp"
#include "tools/inspect/shell.hpp"
#include "tools/inspect/snap.hpp"
#include "tools/inspect/state_report.hpp"
#include "tools/view/jpeg_encoder.hpp"

namespace efgsim {

using Clock = std::chrono::steady_clock;

// The GL context and what draws into it, made and destroyed on the loop thread.
struct ViewLoop::Gl {
  Gl(int w, int h, render::GlBackend backend, int quality, float fps)
      : context(w, h, backend), overlay(w, h, fps), jpeg(w, h, quality) {}
  ~Gl() { context.makeCurrent(); }  // the painter and overlay free their GL objects in it
  render::OffscreenGl context;
  render::Painter painter;
  render::Overlay overlay;
  JpegEncoder jpeg;
  std::vector<std::uint8_t> rgba;
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();  // framing so far
  bool framed = false;
  std::unique_ptr<render::MovieWriter> movie;
  std::filesystem::path moviePath;
};

ViewLoop::ViewLoop(const ViewOptions& o, const volatile std::sig_atomic_t* ctrlC)
    : o_(o), ctrlC_(ctrlC) {
  const auto gl = render::parseGlBackend(o_.gl);
  if (!gl) throw std::invalid_argument("--gl " + o_.gl + ": expected auto, egl or osmesa");
  session_ = std::make_unique<InspectSession>(o_.scene, o_.sets, &interrupt_);
  shell_ = std::make_unique<InspectShell>(*session_, *gl);
  panel_ = std::make_unique<ControlPanel>(*session_);
  const std::filesystem::path base = std::filesystem::temp_directory_path();
  std::string tmpl = (base / "efgsim-view-XXXXXX").string();
  if (!::mkdtemp(tmpl.data()))
    throw std::runtime_error(
        fmt::format("cannot make a working directory under {}", base.string()));
  dir_ = tmpl;
  status_.tReached = session_->state().t;
  publishState();
}

ViewLoop::~ViewLoop() {
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

// ---- from any thread ----

void ViewLoop::post(std::function<void()> task) {
  {
    std::lock_guard lock(m_);
    if (stopping_) throw ViewUnavailable("the session has ended");
    if (tasks_.size() >= kMaxTasks) throw ViewUnavailable("the session is busy: try again");
    tasks_.push_back(std::move(task));
  }
  wake_.notify_all();
}

ViewLoop::Reply ViewLoop::command(const std::string& line) {
  auto done = std::make_shared<std::promise<Reply>>();
  std::future<Reply> reply = done->get_future();
  post([this, line, done] { done->set_value(execute(line, "command")); });
  try {
    return reply.get();
  } catch (const std::future_error&) {  // the loop ended with the task unrun
    throw ViewUnavailable("the session has ended");
  }
}

std::string ViewLoop::framePng() {
  auto done = std::make_shared<std::promise<std::string>>();
  std::future<std::string> png = done->get_future();
  post([this, done] {
    try {
      const std::filesystem::path f = work("frame.png");
      render::writePng(f, o_.width, o_.height, gl_->rgba);
      std::ifstream in(f, std::ios::binary);
      done->set_value(std::string(std::istreambuf_iterator<char>(in), {}));
    } catch (...) {
      done->set_exception(std::current_exception());
    }
  });
  try {
    return png.get();
  } catch (const std::future_error&) {
    throw ViewUnavailable("the session has ended");
  }
}

bool ViewLoop::input(std::vector<InputEvent> events) {
  if (!input_.push(std::move(events))) return false;
  { std::lock_guard lock(m_); }  // the loop is waiting or will see the events: no lost wake-up
  wake_.notify_all();
  return true;
}

std::string ViewLoop::stateJson() const {
  std::lock_guard lock(m_);
  return stateJson_;
}

std::string ViewLoop::viewJson(long since) const {
  std::lock_guard lock(m_);
  nlohmann::json j;
  j["playing"] = published_.playing;
  j["speed"] = published_.speed;
  j["busy"] = published_.busy;
  j["recording"] = published_.recording;
  j["t_reached"] = published_.tReached;
  j["frames"] = framesDrawn_;
  j["width"] = o_.width;
  j["height"] = o_.height;
  j["scene"] = o_.scene;
  j["sets"] = sets_;
  nlohmann::json w = nlohmann::json::object();
  for (const auto& [id, r] : widgets_) w[id] = {r.x0, r.y0, r.x1, r.y1};
  j["widgets"] = w;
  nlohmann::json n = nlohmann::json::array();
  for (const Notice& e : notices_)
    if (e.id > since)
      n.push_back({{"id", e.id},
                   {"source", e.source},
                   {"line", e.line},
                   {"text", e.text},
                   {"ok", e.ok},
                   {"download", e.download}});
  j["notices"] = n;
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::optional<std::string> ViewLoop::download(const std::string& name) const {
  std::filesystem::path f;
  {
    std::lock_guard lock(m_);
    const auto it = downloads_.find(name);
    if (it == downloads_.end()) return std::nullopt;
    f = it->second;
  }
  std::ifstream in(f, std::ios::binary);
  if (!in) return std::nullopt;
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void ViewLoop::stop() {
  {
    std::lock_guard lock(m_);
    stopping_ = true;
  }
  interrupt_ = 1;
  wake_.notify_all();
}

// ---- on the loop thread ----

std::string ViewLoop::run() {
  const auto backend = render::parseGlBackend(o_.gl);
  gl_ = std::make_unique<Gl>(o_.width, o_.height, *backend, o_.quality, static_cast<float>(o_.fps));
  shell_->setProgress([this](const State&) { progress(); });
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o_.fps));
  lastAdvance_ = lastFrame_ = Clock::now();
  drawFrame(false);  // the first frame before any request is served
  Clock::time_point next = lastFrame_ + period;
  for (;;) {
    if (ctrlC_ && *ctrlC_) break;
    {
      std::lock_guard lock(m_);
      if (stopping_) break;
    }
    runTasks();
    if (status_.playing) advance();
    drawFrame(false);
    // Frames on a fixed cadence (counted from the start, not from the last frame, which would
    // add each frame's own time to the period); a frame late by more than a period restarts it.
    const Clock::time_point now = Clock::now();
    if (now >= next) next = now - next > period ? now + period : next + period;
    // Until the next frame is due, or sooner when a request or input arrives.
    std::unique_lock lock(m_);
    wake_.wait_until(lock, next, [&] {
      return stopping_ || !tasks_.empty() || input_.pending() || (ctrlC_ && *ctrlC_);
    });
  }
  return finish();
}

// The ending: the mailbox is closed (waiting requests get 503), a recording is finished, and
// unless the last state was saved it is written as a checkpoint the user is told about.
std::string ViewLoop::finish() {
  std::deque<std::function<void()>> abandoned;
  {
    std::lock_guard lock(m_);
    stopping_ = true;
    abandoned.swap(tasks_);
  }
  abandoned.clear();  // their promises break: the waiting handlers answer 503
  frames_.close();
  if (gl_->movie) toggleRecording();
  std::string out = fmt::format("efgsim view: stopped at t = {:.6f} (step {})", session_->state().t,
                                session_->state().step);
  if (dirty_) {
    const std::filesystem::path last =
        std::filesystem::temp_directory_path() /
        fmt::format("efgsim-view-{}-last.checkpoint.json", ::getpid());
    try {
      session_->save(last.string());
      out += fmt::format(
          "; the session was not saved: its last state is in {} (efgsim inspect {} then "
          "`load {}`)",
          last.string(), o_.scene, last.string());
    } catch (const std::exception& e) {
      out +=
          fmt::format("; the last state could not be written to {}: {}", last.string(), e.what());
    }
  }
  gl_.reset();
  return out;
}

void ViewLoop::runTasks() {
  for (;;) {
    std::function<void()> task;
    {
      std::lock_guard lock(m_);
      if (tasks_.empty() || stopping_ || (ctrlC_ && *ctrlC_)) return;
      task = std::move(tasks_.front());
      tasks_.pop_front();
    }
    task();
  }
}

// Playing: the simulated time the wall clock asks for since the last frame (at most 0.1 s of
// wall time's worth, so that a slow model slows the picture instead of piling up work).
void ViewLoop::advance() {
  const Clock::time_point now = Clock::now();
  const double wall = std::min(0.1, std::chrono::duration<double>(now - lastAdvance_).count());
  lastAdvance_ = now;
  const double tEnd = session_->model().solver.tEnd;
  if (session_->simulator().finished(session_->state())) {
    status_.playing = false;
    return;
  }
  // The simulated clock runs from where playing started; the steps reach the first step at or
  // after it (an overshoot of up to dt is not added to the next frame's time).
  playClock_ =
      std::max(playClock_, session_->state().t - session_->simulator().dt()) + status_.speed * wall;
  const double target = std::min(tEnd, playClock_);
  if (target <= session_->state().t) return;
  interrupt_ = 0;
  const RunResult r = session_->until(target);
  dirty_ = true;
  status_.tReached = std::max(status_.tReached, session_->state().t);
  if (r.failed || r.finished || r.interrupted) status_.playing = false;
  if (r.failed) notice("play", "", "the solver failed: " + r.message, false);
}

// One frame: the configuration, the overlay and the panel, with the pending input; read back,
// encoded, published, recorded; then what the panel was used for.
void ViewLoop::drawFrame(bool busy) {
  const Snapshot snap = makeSnapshot(session_->dynamics(), session_->state(), 240);
  Eigen::Vector2d lo, hi;
  snapshotBounds(snap, lo, hi);
  // The framing only grows (a camera that followed every frame would shake).
  if (!gl_->framed) {
    gl_->lo = lo;
    gl_->hi = hi;
    gl_->framed = true;
  }
  gl_->lo = gl_->lo.cwiseMin(lo);
  gl_->hi = gl_->hi.cwiseMax(hi);
  const render::View view = sessionView(*session_, gl_->lo, gl_->hi, o_.width, o_.height);
  PanelActions actions;
  status_.busy = busy;
  const Clock::time_point now = Clock::now();
  const float dt =
      std::max(1e-3f, static_cast<float>(std::chrono::duration<double>(now - lastFrame_).count()));
  lastFrame_ = now;
  gl_->context.begin(1.0f, 1.0f, 1.0f);
  drawSessionFrame(
      *session_, snap, view, gl_->painter, gl_->overlay, o_.width, o_.height,
      fmt::format("efgsim view {}", o_.scene),
      [&] { panel_->draw(*session_, status_, actions, o_.width, o_.height); },
      [&] { input_.applyFrame(); }, dt);
  gl_->context.read(gl_->rgba);
  auto frame = std::make_shared<http::Frame>();
  frame->jpeg = gl_->jpeg.encode(gl_->rgba);
  frame->t = session_->state().t;
  frame->step = session_->state().step;
  frame->width = o_.width;
  frame->height = o_.height;
  frames_.publish(std::move(frame));
  if (gl_->movie) {  // at the movie's own frame rate: frames repeated or skipped as shown
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o_.fps));
    try {
      for (int k = 0; k < 30 && recordNext_ <= now; ++k, recordNext_ += period)
        gl_->movie->write(gl_->rgba);
    } catch (const std::exception& e) {  // ffmpeg failed (a full disk, ...): no partial movie
      gl_->movie.reset();
      status_.recording = false;
      notice("panel", "record", std::string("the recording failed: ") + e.what(), false);
    }
    if (recordNext_ <= now) recordNext_ = now + period;
  }
  {
    std::lock_guard lock(m_);
    ++framesDrawn_;
    if (!busy) widgets_ = panel_->widgets();  // a busy frame's panel holds only Stop
  }
  publishState();
  if (busy) {
    if (actions.stop) interrupt_ = 1;
    return;
  }
  act(actions);
}

void ViewLoop::act(const PanelActions& a) {
  if (a.togglePlay) {
    status_.playing = !status_.playing;
    lastAdvance_ = Clock::now();
    playClock_ = session_->state().t;
  }
  if (a.speedChanged) status_.speed = a.speed;
  for (const std::string& line : a.commands) execute(line, "panel");
  if (a.snapshot) {
    const std::string f = work("snapshot.png").string();
    const Reply r = execute(fmt::format("snap {} --size {}x{}", f, o_.width, o_.height), "panel");
    if (r.status == kExitDone) {
      std::lock_guard lock(m_);
      downloads_["snapshot.png"] = f;
      notices_.back().download = "snapshot.png";
    }
  }
  if (a.toggleRecord) toggleRecording();
  if (a.save) {
    const std::string f = work("checkpoint.json").string();
    const Reply r = execute("save " + f, "panel");
    if (r.status == kExitDone) {
      dirty_ = false;
      status_.haveCheckpoint = true;
      std::lock_guard lock(m_);
      downloads_["checkpoint.json"] = f;
      notices_.back().download = "checkpoint.json";
    }
  }
  if (a.load && status_.haveCheckpoint)
    execute("load " + work("checkpoint.json").string(), "panel");
}

void ViewLoop::toggleRecording() {
  if (!gl_->movie) {
    gl_->moviePath = work(fmt::format("recording-{}.mp4", ++recordings_));
    try {
      gl_->movie = std::make_unique<render::MovieWriter>(gl_->moviePath, o_.width, o_.height,
                                                         o_.fps, render::MovieFormat::Mp4);
      recordNext_ = Clock::now();
      status_.recording = true;
      notice("panel", "record", "recording the frames shown", true);
    } catch (const std::exception& e) {
      notice("panel", "record", std::string("cannot record: ") + e.what(), false);
    }
    return;
  }
  status_.recording = false;
  try {
    const long n = gl_->movie->frames();
    gl_->movie->finish();
    gl_->movie.reset();
    {
      std::lock_guard lock(m_);
      downloads_["recording.mp4"] = gl_->moviePath;
    }
    notice("panel", "record",
           fmt::format("recorded {} frames ({:.1f} s)", n, static_cast<double>(n) / o_.fps), true,
           "recording.mp4");
  } catch (const std::exception& e) {
    gl_->movie.reset();  // removes the partial movie
    notice("panel", "record", std::string("the recording failed: ") + e.what(), false);
  }
}

// Runs a command line through the shell, live frames drawn while it steps.
ViewLoop::Reply ViewLoop::execute(const std::string& line, const std::string& source) {
  interrupt_ = 0;
  status_.busyWith = line.substr(0, 80);
  const double tBefore = session_->state().t;
  const long stepBefore = session_->state().step;
  Reply r;
  r.status = shell_->execute(line);
  r.text = shell_->takeOutput();
  if (r.status != kExitDone) r.text += shell_->lastError() + "\n";
  status_.busyWith.clear();
  playClock_ = session_->state().t;  // playing goes on from where the command left the state
  if (session_->state().t != tBefore || session_->state().step != stepBefore) dirty_ = true;
  status_.tReached = std::max(status_.tReached, session_->state().t);
  std::string last = r.text;
  while (!last.empty() && last.back() == '\n') last.pop_back();
  status_.status = last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
  notice(source, line, r.text, r.status == kExitDone);
  publishState();
  return r;
}

// After every step of a running command: a live frame when one is due, and the only input
// handled then is the panel's Stop (or Ctrl-C).
void ViewLoop::progress() {
  if (ctrlC_ && *ctrlC_) interrupt_ = 1;
  {
    std::lock_guard lock(m_);
    if (stopping_) interrupt_ = 1;
  }
  if (Clock::now() - lastFrame_ < std::chrono::duration<double>(1.0 / o_.fps)) return;
  status_.tReached = std::max(status_.tReached, session_->state().t);
  drawFrame(true);
}

void ViewLoop::notice(std::string source, std::string line, std::string text, bool ok,
                      std::string download) {
  std::lock_guard lock(m_);
  notices_.push_back(Notice{nextNotice_++, std::move(source), std::move(line), std::move(text),
                            std::move(download), ok});
  while (notices_.size() > 100) notices_.pop_front();
}

// What the HTTP handlers read, copied under the lock (the session itself is the loop's).
void ViewLoop::publishState() {
  std::string j = efgsim::stateJson(*session_);
  std::lock_guard lock(m_);
  stateJson_ = std::move(j);
  published_ = status_;
  sets_ = session_->sets();
}

}  // namespace efgsim
