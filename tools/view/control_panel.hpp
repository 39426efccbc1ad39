#pragma once
// The Dear ImGui control panel of efgsim view, drawn into the session's offscreen frame and
// used through the browser's input: play/pause, step, back, speed, a time slider over the
// states kept, a slider per load amplitude and per end-stop stiffness, snapshot, record, save
// and load. The panel changes nothing itself: what the user did comes back as Actions, most of
// them inspect command lines (`step 1`, `set load.torque.moment 70`, `back 12`), which the view
// runs through the same InspectShell as its command line.
#include <map>
#include <string>
#include <vector>

#include "tools/inspect/session.hpp"

namespace efgsim {

// What the panel shows besides the session (owned by the view loop).
struct PanelStatus {
  bool playing = false;
  double speed = 1.0;  // simulated time per second of wall time
  bool busy = false;   // a command is running (only Stop is offered)
  std::string busyWith;
  bool recording = false;
  bool haveCheckpoint = false;  // Save was used: Load restores it
  double tReached = 0.0;        // the latest t the session has been at (the time slider's end)
  std::string status;           // the last reply or error, one line
};

// What the user did in one frame.
struct PanelActions {
  std::vector<std::string> commands;  // inspect command lines, in order
  bool togglePlay = false;
  bool speedChanged = false;
  double speed = 1.0;
  bool snapshot = false, toggleRecord = false, save = false, load = false, stop = false;
};

// A widget's rectangle in frame pixels (top left origin): GET /view lists them, so that a
// script can click the panel (the browser test, the benchmark).
struct WidgetRect {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

class ControlPanel {
 public:
  // The sliders come from the scene as first built: every non-zero load field and every end
  // stop, with ranges around their first values.
  explicit ControlPanel(const InspectSession& session);
  // Inside an ImGui frame of a width x height image: draws the panel, fills `out`.
  void draw(const InspectSession& session, const PanelStatus& status, PanelActions& out, int width,
            int height);
  // Empty until the panel has been drawn three times: an auto-sized ImGui window is hidden in
  // its first frame and hovered only from the frame after it has its size (a click sent at
  // the first frame's rectangles could fall on nothing).
  const std::map<std::string, WidgetRect>& widgets() const {
    static const std::map<std::string, WidgetRect> none;
    return frames_ >= 3 ? widgets_ : none;
  }

 private:
  struct Slider {
    std::string label;  // shown
    std::string path;   // the set PATH
    double first = 0;   // the value the scene started with
    double lo = 0, hi = 0;
    bool logarithmic = false;
    enum class Field { Moment, Force, Distributed, DistributedMoment, Stiffness } field;
    std::size_t index = 0;  // the load or joint
    double fx = 0, fy = 0;  // Force, Distributed: the first vector, scaled by the slider's factor
    float value = 0;        // while dragged
    bool dragging = false;
  };
  void transport(const InspectSession& session, const PanelStatus& status, PanelActions& out);
  void timeSlider(const InspectSession& session, const PanelStatus& status, PanelActions& out);
  void sceneSliders(const InspectSession& session, PanelActions& out);
  void outputs(const PanelStatus& status, PanelActions& out);
  void remember(const std::string& id);
  void rememberTrack(const std::string& id);
  double current(const InspectSession& session, const Slider& s) const;
  std::vector<Slider> sliders_;
  std::map<std::string, WidgetRect> widgets_;
  long frames_ = 0;
  float speedLog_ = 0.0f;  // log10 of the speed while dragged
  bool speedDragging_ = false;
  float timeValue_ = 0.0f;
  bool timeDragging_ = false;
};

}  // namespace efgsim
