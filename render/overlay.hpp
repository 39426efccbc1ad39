#pragma once
// The Dear ImGui overlay, rendered offscreen into the current frame (no window, no platform
// backend: display size, delta time and fonts are set here): time label, legend, a state table
// and a small plot of the energy history.
#include <functional>
#include <string>
#include <vector>

#include "render/painter.hpp"

namespace efgsim::render {

struct OverlayData {
  double t = 0.0;
  long step = 0;
  double kinetic = 0, strain = 0, stop = 0, work = 0, total = 0;
  double drift = 0;  // E_total relative to the largest energy so far
  bool hasGravity = false;
  double gravity = 0;  // E_gravity (a row only with gravity)
  struct JointRow {
    std::string name;
    double xi = 0, xiDot = 0, residual = 0, stopForce = 0;
    std::string contact;  // "free", "engaged: end", "engaged: start"
  };
  std::vector<JointRow> joints;
  struct DriveRow {  // a motor (engine/drive.hpp)
    std::string name;
    std::string component;  // "u", "v" or "phi"
    double rate = 0;        // g'(t) [length/time] or [rad/time]
  };
  std::vector<DriveRow> drives;
  std::vector<float> energyHistory;  // E_kin + E_strain + E_stop (+ E_gravity) per frame
  std::vector<std::pair<std::string, Color>> legend;
  std::string caption;  // e.g. the command that made the frame
};

// Each Overlay has its own Dear ImGui context (made current by draw()), so that overlays of
// different sizes can live on one thread (efgsim view's frames and a snapshot).
class Overlay {
 public:
  Overlay(int width, int height, float fps);  // needs a current GL 3.3 context; throws RenderError
  ~Overlay();  // needs the same GL context current (OffscreenGl::makeCurrent)
  Overlay(const Overlay&) = delete;
  Overlay& operator=(const Overlay&) = delete;
  // The time label and legend, with `panel` the state table and energy plot; `more` draws
  // further windows into the same ImGui frame (efgsim view's control panel), `input` sets the
  // frame's input (mouse, keys) before it begins. The delta time is 1/fps unless `deltaTime`.
  void draw(const OverlayData& d, bool panel, const std::function<void()>& more = {},
            const std::function<void()>& input = {}, float deltaTime = 0.0f);

 private:
  void drawLegend(const OverlayData& d, float s);
  void drawPanel(const OverlayData& d, float s);
  int w_, h_;
  float dt_;
  void* context_ = nullptr;  // ImGuiContext*
};

}  // namespace efgsim::render
