#pragma once
// efgsim view's session thread: the inspect session (tools/inspect/session.hpp) with its shell,
// played, stepped and changed from the browser, and drawn offscreen as the overlay of `render`
// plus the Dear ImGui control panel (tools/view/control_panel.hpp). The thread that calls run()
// owns the session, the GL context and ImGui; the HTTP handlers reach them only through the
// calls below, which post work to that thread (a bounded mailbox) and wait for it, or read what
// the loop published (state JSON, frames). A slow or vanished client therefore never stalls the
// simulation: frames go to a FrameChannel that keeps only the newest.
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "tools/view/control_panel.hpp"
#include "tools/view/frame_channel.hpp"
#include "tools/view/imgui_input.hpp"

namespace efgsim {

class InspectSession;
class InspectShell;

struct ViewOptions {
  std::string scene;
  std::vector<std::string> sets;
  int width = 1280, height = 720;
  double fps = 30.0;  // frames drawn per second (more while the panel is used)
  std::string gl = "auto";
  int quality = 80;  // JPEG
};

// The loop stopped or its mailbox is full: the request is answered 503.
struct ViewUnavailable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class ViewLoop {
 public:
  // Loads and builds the scene (SceneError) and makes the working directory for snapshots,
  // recordings and checkpoints. `ctrlC` is polled (Ctrl-C ends the loop).
  ViewLoop(const ViewOptions& o, const volatile std::sig_atomic_t* ctrlC);
  ~ViewLoop();
  ViewLoop(const ViewLoop&) = delete;
  ViewLoop& operator=(const ViewLoop&) = delete;

  // ---- from any thread ----
  struct Reply {
    int status = 0;    // kExitDone or the class of the failure (tools/common/exit_status.hpp)
    std::string text;  // what the command printed, then its error
  };
  // Runs one inspect command line on the loop thread; throws ViewUnavailable.
  Reply command(const std::string& line);
  // `state --json` of the latest state drawn.
  std::string stateJson() const;
  // The view's own status as JSON: playing, speed, the panel's widgets, notices after `since`.
  std::string viewJson(long since) const;
  // The browser's input for the panel; false if too many events are pending.
  bool input(std::vector<InputEvent> events);
  // The current frame as PNG (drawn on the loop thread); throws ViewUnavailable.
  std::string framePng();
  // A file the panel made for download: "snapshot.png", "recording.mp4", "checkpoint.json".
  std::optional<std::string> download(const std::string& name) const;
  // Stops the command that is running (as Ctrl-C does in inspect).
  void interruptCommand() { interrupt_ = 1; }
  const http::FrameChannel& frames() const { return frames_; }
  int width() const { return o_.width; }
  int height() const { return o_.height; }

  // ---- on the loop thread ----
  // Draws and plays until stop() or Ctrl-C; throws render::RenderError if no GL context can be
  // made. Returns what to tell the user at the end (where the last state was written).
  std::string run();
  void stop();

 private:
  struct Gl;
  struct Notice {
    long id = 0;
    std::string source, line, text, download;
    bool ok = true;
  };
  void post(std::function<void()> task);
  void runTasks();
  void advance();
  void drawFrame(bool busy);
  void act(const PanelActions& a);
  Reply execute(const std::string& line, const std::string& source);
  void progress();
  void toggleRecording();
  void notice(std::string source, std::string line, std::string text, bool ok,
              std::string download = {});
  void publishState();
  std::filesystem::path work(const std::string& name) const { return dir_ / name; }
  std::string finish();

  ViewOptions o_;
  const volatile std::sig_atomic_t* ctrlC_;
  volatile std::sig_atomic_t interrupt_ = 0;
  std::unique_ptr<InspectSession> session_;
  std::unique_ptr<InspectShell> shell_;
  std::unique_ptr<ControlPanel> panel_;
  std::unique_ptr<Gl> gl_;
  std::filesystem::path dir_;  // private working directory, removed at the end
  http::FrameChannel frames_;
  InputQueue input_;
  PanelStatus status_;
  std::chrono::steady_clock::time_point lastAdvance_, lastFrame_, recordNext_;
  double playClock_ = 0.0;  // the simulated time playing has reached [time]
  long recordings_ = 0;
  bool dirty_ = false;  // the state changed since the start or the last Save

  mutable std::mutex m_;  // guards what follows
  std::condition_variable wake_;
  std::deque<std::function<void()>> tasks_;
  bool stopping_ = false, running_ = false;
  std::string stateJson_;
  PanelStatus published_;  // status_ as of the last frame
  std::vector<std::string> sets_;
  long framesDrawn_ = 0;  // frames published so far
  std::map<std::string, WidgetRect> widgets_;
  std::deque<Notice> notices_;
  long nextNotice_ = 1;
  std::map<std::string, std::filesystem::path> downloads_;
  static constexpr std::size_t kMaxTasks = 64;
};

}  // namespace efgsim
