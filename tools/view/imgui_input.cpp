#include "tools/view/imgui_input.hpp"

#include <cmath>
#include <fmt/format.h>
#include <imgui.h>
#include <nlohmann/json.hpp>
#include <utility>

namespace efgsim {
namespace {

// The browser's KeyboardEvent.key names of the keys ImGui's widgets use.
struct KeyName {
  const char* name;
  ImGuiKey key;
};
const KeyName kKeys[] = {
    {"Tab", ImGuiKey_Tab},
    {"ArrowLeft", ImGuiKey_LeftArrow},
    {"ArrowRight", ImGuiKey_RightArrow},
    {"ArrowUp", ImGuiKey_UpArrow},
    {"ArrowDown", ImGuiKey_DownArrow},
    {"PageUp", ImGuiKey_PageUp},
    {"PageDown", ImGuiKey_PageDown},
    {"Home", ImGuiKey_Home},
    {"End", ImGuiKey_End},
    {"Insert", ImGuiKey_Insert},
    {"Delete", ImGuiKey_Delete},
    {"Backspace", ImGuiKey_Backspace},
    {" ", ImGuiKey_Space},
    {"Enter", ImGuiKey_Enter},
    {"Escape", ImGuiKey_Escape},
    {"a", ImGuiKey_A},
    {"c", ImGuiKey_C},
    {"v", ImGuiKey_V},
    {"x", ImGuiKey_X},
    {"y", ImGuiKey_Y},
    {"z", ImGuiKey_Z},
};

using json = nlohmann::json;

[[noreturn]] void bad(std::size_t i, const std::string& what) {
  throw InputParseError(fmt::format("events[{}]: {}", i, what));
}

double numberField(const json& e, std::size_t i, const char* name, double lo, double hi) {
  const auto it = e.find(name);
  if (it == e.end() || !it->is_number()) bad(i, fmt::format("'{}' must be a number", name));
  const double v = it->get<double>();
  if (!std::isfinite(v) || v < lo || v > hi)
    bad(i, fmt::format("'{}' = {} lies outside [{}, {}]", name, v, lo, hi));
  return v;
}

bool flag(const json& e, const char* name) {
  const auto it = e.find(name);
  return it != e.end() && it->is_boolean() && it->get<bool>();
}

InputEvent parseEvent(const json& e, std::size_t i, int width, int height) {
  if (!e.is_object()) bad(i, "an event must be an object");
  const auto type = e.find("type");
  if (type == e.end() || !type->is_string()) bad(i, "'type' must be a string");
  const std::string t = type->get<std::string>();
  InputEvent ev;
  if (t == "move" || t == "down" || t == "up") {
    ev.kind = t == "move" ? InputEvent::Kind::Move
                          : (t == "down" ? InputEvent::Kind::Down : InputEvent::Kind::Up);
    ev.x = static_cast<float>(numberField(e, i, "x", -1.0, width + 1.0));
    ev.y = static_cast<float>(numberField(e, i, "y", -1.0, height + 1.0));
    if (t != "move") ev.button = static_cast<int>(numberField(e, i, "button", 0, 2));
  } else if (t == "wheel") {
    ev.kind = InputEvent::Kind::Wheel;
    ev.wheelX = e.contains("dx") ? static_cast<float>(numberField(e, i, "dx", -100, 100)) : 0.0f;
    ev.wheelY = e.contains("dy") ? static_cast<float>(numberField(e, i, "dy", -100, 100)) : 0.0f;
  } else if (t == "key") {
    ev.kind = InputEvent::Kind::Key;
    const auto k = e.find("key");
    if (k == e.end() || !k->is_string()) bad(i, "'key' must be a string");
    const std::string name = k->get<std::string>();
    for (const KeyName& kn : kKeys)
      if (name == kn.name) ev.key = kn.key;
    if (ev.key < 0) bad(i, fmt::format("key '{}' is not one the panel uses", name.substr(0, 32)));
    ev.down = flag(e, "down");
    ev.ctrl = flag(e, "ctrl");
    ev.shift = flag(e, "shift");
    ev.alt = flag(e, "alt");
  } else if (t == "char") {
    ev.kind = InputEvent::Kind::Char;
    const auto c = e.find("text");
    if (c == e.end() || !c->is_string()) bad(i, "'text' must be a string");
    ev.text = c->get<std::string>();  // nlohmann::json checked it is UTF-8
    if (ev.text.size() > 32) bad(i, "'text' is longer than 32 bytes");
  } else if (t == "leave") {
    ev.kind = InputEvent::Kind::Leave;
  } else {
    bad(i, fmt::format("unknown type '{}' (move, down, up, wheel, key, char, leave)",
                       t.substr(0, 32)));
  }
  return ev;
}

}  // namespace

std::vector<InputEvent> parseInputEvents(std::string_view text, int width, int height) {
  json doc = json::parse(text.begin(), text.end(), nullptr, false);
  if (doc.is_discarded()) throw InputParseError("the body is not JSON");
  if (!doc.is_object() || !doc.contains("events") || !doc["events"].is_array())
    throw InputParseError("expected {\"events\": [...]}");
  const json& list = doc["events"];
  if (list.size() > kMaxEvents)
    throw InputParseError(fmt::format("{} events: at most {} at a time", list.size(), kMaxEvents));
  std::vector<InputEvent> out;
  out.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i)
    out.push_back(parseEvent(list[i], i, width, height));
  return out;
}

bool InputQueue::push(std::vector<InputEvent> events) {
  std::lock_guard lock(m_);
  if (q_.size() + events.size() > kMaxPending) return false;
  for (auto& e : events) q_.push_back(std::move(e));
  return true;
}

bool InputQueue::pending() const {
  std::lock_guard lock(m_);
  return !q_.empty();
}

void InputQueue::applyFrame() {
  ImGuiIO& io = ImGui::GetIO();
  // ImGui 1.86 looks keys up through io.KeyMap into io.KeysDown: the ImGuiKey_ values index both.
  for (int k = 0; k < ImGuiKey_COUNT; ++k) io.KeyMap[k] = k;
  std::lock_guard lock(m_);
  while (!q_.empty()) {
    const InputEvent e = std::move(q_.front());
    q_.pop_front();
    switch (e.kind) {
      case InputEvent::Kind::Move:
        io.MousePos = ImVec2(e.x, e.y);
        // While a button is held every move is a frame of its own: a drag is seen step by step.
        for (const bool held : io.MouseDown)
          if (held) return;
        break;
      case InputEvent::Kind::Leave:
        io.MousePos = ImVec2(-FLT_MAX, -FLT_MAX);
        break;
      case InputEvent::Kind::Down:
      case InputEvent::Kind::Up:
        io.MousePos = ImVec2(e.x, e.y);
        io.MouseDown[e.button] = e.kind == InputEvent::Kind::Down;
        return;  // the transition gets this frame
      case InputEvent::Kind::Wheel:
        io.MouseWheel += e.wheelY;
        io.MouseWheelH += e.wheelX;
        break;
      case InputEvent::Kind::Key:
        io.KeysDown[e.key] = e.down;
        io.KeyCtrl = e.ctrl;
        io.KeyShift = e.shift;
        io.KeyAlt = e.alt;
        return;
      case InputEvent::Kind::Char:
        io.AddInputCharactersUTF8(e.text.c_str());
        break;
    }
  }
}

}  // namespace efgsim
