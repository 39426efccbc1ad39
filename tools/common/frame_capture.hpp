#pragma once
// The frames of `efgsim render`, taken while simulating: the snapshot and the overlay's data
// at each frame time. The steps land on every frame time (Simulator::setLandingTimes, the
// mechanism of a study's metric times), so that frame k shows the state at times[k] exactly,
// not at the first step after it.
#include <cstddef>
#include <functional>
#include <vector>

#include "engine/simulator.hpp"
#include "engine/snapshot.hpp"
#include "render/overlay.hpp"

namespace efgsim {

struct Frame {
  Snapshot snap;
  render::OverlayData data;  // data.t is the frame's time
  int contact = -1;          // >= 0: not a frame time but the start of this contact (--events)
};

// What the simulation leaves for the drawing: a frame at each time reached; ok = no step
// failed (the failure is sim.failure()); stopped = interrupted() stopped it.
struct Captured {
  std::vector<Frame> frames;
  bool ok = true;
  bool stopped = false;
};

// What landOnTimes did: `frames` times reached (atFrame called for each); ok = no step failed
// (the failure is sim.failure()); stopped = interrupted() stopped it.
struct Landed {
  std::size_t frames = 0;
  bool ok = true;
  bool stopped = false;
};

// Called with the state at a contact's engagement (its instant inside a step): `contact`
// indexes sim.contacts().
using EngageVisit = std::function<void(std::size_t contact, const State&)>;

// Advances s from its time until the last of `times` (sorted, within [s.t, t_end]) is reached,
// a step fails or interrupted(), calling atFrame(k, state at times[k]) for every time in order
// (the steps land on them) and afterStep(s) after each accepted step. With atEngage, also
// atEngage(contact, state) at every engagement the steps locate (Simulator::setEventVisitor;
// constant steps only), in time order with the frames (a frame at the same time first). The
// landing times and the event visitor are cleared again before it returns. The one mechanism
// of render's frames, drawn or written.
Landed landOnTimes(Simulator& sim, State& s, const std::vector<double>& times,
                   const std::function<void(std::size_t, const State&)>& atFrame,
                   const std::function<void(const State&)>& afterStep = {},
                   const EngageVisit& atEngage = {});

// Advances s from its time until the last of `times` (sorted, within [s.t, t_end]) is reached,
// a step fails or interrupted(), keeping a frame at every time, and with `events` one at
// every engagement's start too (Frame::contact), in time order. `progress(t)` is called after
// each step. The landing times are cleared again before it returns.
Captured captureFrames(const Dynamics& dyn, Simulator& sim, State& s,
                       const std::vector<double>& times,
                       const std::function<void(double)>& progress = {}, bool events = false);

}  // namespace efgsim
