#include "tools/view/control_panel.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <imgui.h>

#include "engine/number_text.hpp"

namespace efgsim {
namespace {

// "load.torque" (the scene's key of an entry) or the entry's index: what `set` addresses.
std::string entryPath(const std::string& key, const char* table, std::size_t index) {
  return key.empty() ? fmt::format("{}.{}", table, index) : key;
}

// A load amplitude's slider range: up to twice its first size either way.
void symmetricRange(double first, double& lo, double& hi) {
  const double a = 2.0 * std::abs(first);
  lo = -a;
  hi = a;
}

}  // namespace

ControlPanel::ControlPanel(const InspectSession& session) {
  const ModelSpec& spec = session.scene().spec;
  for (std::size_t i = 0; i < spec.loads.size(); ++i) {
    const LoadSpec& l = spec.loads[i];
    const std::string base = entryPath(l.key, "load", i);
    auto add = [&](const char* field, Slider::Field f, double first, double fx, double fy) {
      Slider s;
      s.label = base.substr(base.find('.') + 1) + " " + field;
      s.path = base + "." + field;
      s.field = f;
      s.index = i;
      s.first = first;
      s.fx = fx;
      s.fy = fy;
      if (f == Slider::Field::Force || f == Slider::Field::Distributed) {
        s.lo = -2.0;  // a factor on the first vector
        s.hi = 2.0;
      } else {
        symmetricRange(first, s.lo, s.hi);
      }
      sliders_.push_back(s);
    };
    if (l.kind == LoadSpec::Kind::Point) {
      if (l.moment != 0.0) add("moment", Slider::Field::Moment, l.moment, 0, 0);
      if (l.force.norm() != 0.0) add("force", Slider::Field::Force, 1.0, l.force.x(), l.force.y());
    } else {
      if (l.m != 0.0) add("m", Slider::Field::DistributedMoment, l.m, 0, 0);
      if (l.q.norm() != 0.0) add("q", Slider::Field::Distributed, 1.0, l.q.x(), l.q.y());
    }
  }
  for (std::size_t j = 0; j < spec.joints.size(); ++j) {
    const JointSpec& jt = spec.joints[j];
    if (!jt.stop.enabled) continue;
    Slider s;
    s.label = "stop " + jt.name + " k";
    s.path = entryPath(jt.key, "joint", j) + ".end_stop.stiffness";
    s.field = Slider::Field::Stiffness;
    s.index = j;
    s.first = jt.stop.stiffness;
    s.lo = jt.stop.stiffness / 1000.0;
    s.hi = jt.stop.stiffness * 1000.0;
    s.logarithmic = true;
    sliders_.push_back(s);
  }
}

// The slider's value in the session's current scene (after any `set`).
double ControlPanel::current(const InspectSession& session, const Slider& s) const {
  const ModelSpec& spec = session.scene().spec;
  if (s.field == Slider::Field::Stiffness)
    return s.index < spec.joints.size() ? spec.joints[s.index].stop.stiffness : s.first;
  if (s.index >= spec.loads.size()) return s.first;
  const LoadSpec& l = spec.loads[s.index];
  const double first = std::hypot(s.fx, s.fy);
  switch (s.field) {
    case Slider::Field::Moment:
      return l.moment;
    case Slider::Field::DistributedMoment:
      return l.m;
    case Slider::Field::Force:  // the component along the first vector, as a factor
      return (l.force.x() * s.fx + l.force.y() * s.fy) / (first * first);
    case Slider::Field::Distributed:
      return (l.q.x() * s.fx + l.q.y() * s.fy) / (first * first);
    default:
      return s.first;
  }
}

void ControlPanel::remember(const std::string& id) {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  widgets_[id] = WidgetRect{a.x, a.y, b.x, b.y};
}

// A slider's track only (its item rectangle includes the label): where a click sets a value.
void ControlPanel::rememberTrack(const std::string& id) {
  const ImVec2 a = ImGui::GetItemRectMin();
  widgets_[id] = WidgetRect{a.x, a.y, a.x + ImGui::CalcItemWidth(), a.y + ImGui::GetFrameHeight()};
}

void ControlPanel::draw(const InspectSession& session, const PanelStatus& status, PanelActions& out,
                        int width, int height) {
  widgets_.clear();
  ++frames_;
  const float s = static_cast<float>(height) / 720.0f;
  // Between the state table (top left, 440 wide) and the legend (top right, 230 wide).
  const float x = 460.0f * s, w = std::max(200.0f, static_cast<float>(width) - x - 250.0f * s);
  ImGui::SetNextWindowPos(ImVec2(x, 10.0f * s));
  ImGui::SetNextWindowSize(ImVec2(w, 0.0f));  // height: its contents
  ImGui::SetNextWindowBgAlpha(0.85f);
  ImGui::Begin("efgsim view", nullptr,
               ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::PushItemWidth(w * 0.55f);
  if (status.busy) {
    ImGui::Text("running: %s", status.busyWith.c_str());
    if (ImGui::Button("Stop")) out.stop = true;
    remember("stop");
  } else {
    transport(session, status, out);
    timeSlider(session, status, out);
    sceneSliders(session, out);
    outputs(status, out);
  }
  if (!status.status.empty()) ImGui::TextWrapped("%s", status.status.c_str());
  ImGui::PopItemWidth();
  ImGui::End();
}

// Play/pause, step, back and the speed.
void ControlPanel::transport(const InspectSession& session, const PanelStatus& status,
                             PanelActions& out) {
  const bool atEnd = session.simulator().finished(session.state());
  if (ImGui::Button(status.playing ? "Pause" : "Play")) out.togglePlay = true;
  remember("play");
  ImGui::SameLine();
  ImGui::BeginDisabled(atEnd);
  if (ImGui::Button("Step")) out.commands.push_back("step 1");
  remember("step");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(session.historySize() == 0);
  if (ImGui::Button("Back")) out.commands.push_back("back 1");
  remember("back");
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Reset")) out.commands.push_back("reset");
  remember("reset");
  // The speed on a logarithmic scale, 0.01x to 10x.
  if (!speedDragging_) speedLog_ = static_cast<float>(std::log10(status.speed));
  const std::string label = fmt::format("{:.3g}x", std::pow(10.0, speedLog_));
  if (ImGui::SliderFloat("speed", &speedLog_, -2.0f, 1.0f, label.c_str())) {
    out.speedChanged = true;
    out.speed = std::pow(10.0, static_cast<double>(speedLog_));
  }
  speedDragging_ = ImGui::IsItemActive();
  rememberTrack("speed");
}

// The time slider: from the oldest state kept to the latest reached; back to go earlier (kept
// states), until to go later (computed again: the same steps give the same states).
void ControlPanel::timeSlider(const InspectSession& session, const PanelStatus& status,
                              PanelActions& out) {
  const double t = session.state().t;
  const double lo = session.historyTime(session.historySize());
  const double hi = std::max(status.tReached, t);
  if (!timeDragging_) timeValue_ = static_cast<float>(t);
  const bool enabled = hi > lo;
  ImGui::SliderFloat("time", &timeValue_, static_cast<float>(lo),
                     static_cast<float>(enabled ? hi : lo + 1e-9), "t = %.4f");
  rememberTrack("time");
  timeDragging_ = ImGui::IsItemActive();
  if (!ImGui::IsItemDeactivatedAfterEdit() || !enabled) return;
  const double target = std::clamp(static_cast<double>(timeValue_), lo, hi);
  if (target < t) {
    long n = 1;  // the fewest steps back that reach target
    while (n < session.historySize() && session.historyTime(n) > target) ++n;
    out.commands.push_back(fmt::format("back {}", n));
  } else if (target > t) {
    out.commands.push_back("until " + roundTrip(std::min(target, session.model().solver.tEnd)));
  }
}

// A slider per load amplitude and end-stop stiffness: `set PATH VALUE` when released.
void ControlPanel::sceneSliders(const InspectSession& session, PanelActions& out) {
  for (Slider& sl : sliders_) {
    const std::string id = "slider:" + sl.path;
    if (!sl.dragging) sl.value = static_cast<float>(current(session, sl));
    const bool factor = sl.field == Slider::Field::Force || sl.field == Slider::Field::Distributed;
    ImGui::SliderFloat((sl.label + "##" + sl.path).c_str(), &sl.value, static_cast<float>(sl.lo),
                       static_cast<float>(sl.hi), factor ? "%.3gx" : "%.5g",
                       sl.logarithmic ? ImGuiSliderFlags_Logarithmic : ImGuiSliderFlags_None);
    sl.dragging = ImGui::IsItemActive();
    rememberTrack(id);
    if (!ImGui::IsItemDeactivatedAfterEdit()) continue;
    const double v = static_cast<double>(sl.value);
    if (factor)
      out.commands.push_back(
          fmt::format("set {} [{}, {}]", sl.path, roundTrip(v * sl.fx), roundTrip(v * sl.fy)));
    else
      out.commands.push_back(fmt::format("set {} {}", sl.path, roundTrip(v)));
  }
}

// Snapshot (downloaded by the page), record (an MP4 of the frames shown), save and load.
void ControlPanel::outputs(const PanelStatus& status, PanelActions& out) {
  if (ImGui::Button("Snapshot")) out.snapshot = true;
  remember("snapshot");
  ImGui::SameLine();
  if (ImGui::Button(status.recording ? "Stop recording" : "Record")) out.toggleRecord = true;
  remember("record");
  ImGui::SameLine();
  if (ImGui::Button("Save")) out.save = true;
  remember("save");
  ImGui::SameLine();
  ImGui::BeginDisabled(!status.haveCheckpoint);  // Load restores what Save wrote
  if (ImGui::Button("Load")) out.load = true;
  remember("load");
  ImGui::EndDisabled();
}

}  // namespace efgsim
