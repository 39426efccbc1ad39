#pragma once
// The browser's pointer, wheel and key events for the Dear ImGui panel of efgsim view
// (POST /input, docs/view.md). Dear ImGui 1.86 (Debian 12) reads the input state once per frame,
// so a press and a release that arrive together would fall into one frame and the click be
// lost: the queue hands the events to ImGui frame by frame, each button or key transition in a
// frame of its own, and every move while a button is held too (a drag).
#include <cstddef>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace efgsim {

struct InputEvent {
  enum class Kind { Move, Down, Up, Wheel, Key, Char, Leave } kind = Kind::Move;
  float x = 0, y = 0;            // Move, Down, Up: frame pixels from the top left
  int button = 0;                // Down, Up: 0 left, 1 right, 2 middle
  float wheelX = 0, wheelY = 0;  // Wheel: lines (positive: away from the user / right)
  int key = -1;                  // Key: an ImGuiKey_ value
  bool down = false;             // Key: pressed or released
  bool ctrl = false, shift = false, alt = false;  // Key: the modifiers at the time
  std::string text;                               // Char: UTF-8, at most 32 bytes
};

// A body that is not a list of events: the message names the event and the field.
struct InputParseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses {"events": [{"type": "move", "x": 10, "y": 20}, {"type": "down", "button": 0}, ...]}
// (at most kMaxEvents; positions within the width x height frame); throws InputParseError.
std::vector<InputEvent> parseInputEvents(std::string_view json, int width, int height);
inline constexpr std::size_t kMaxEvents = 256;

class InputQueue {
 public:
  // Appends events; false (nothing appended) if that would hold more than kMaxPending.
  bool push(std::vector<InputEvent> events);
  // On the thread of the frame, before ImGui::NewFrame: hands the current ImGui context the
  // events up to and including the next button or key transition.
  void applyFrame();
  bool pending() const;
  static constexpr std::size_t kMaxPending = 1024;

 private:
  mutable std::mutex m_;
  std::deque<InputEvent> q_;
};

}  // namespace efgsim
