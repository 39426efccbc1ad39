#include "tools/common/frame_capture.hpp"

#include <algorithm>
#include <utility>

#include "tools/common/interrupt.hpp"
#include "tools/common/overlay_data.hpp"

namespace efgsim {

namespace {

// The states visited at landing times during the step being taken, by frame index. A redone
// step (an end stop acted) visits again: the last visit counts. Only an accepted step's
// states become frames.
class Landings {
 public:
  void visit(std::size_t k, const State& s) {
    for (auto& [index, state] : pending_)
      if (index == k) {
        state = s;
        return;
      }
    pending_.emplace_back(k, s);
  }
  const State* find(std::size_t k) const {
    for (const auto& [index, state] : pending_)
      if (index == k) return &state;
    return nullptr;
  }
  void clear() { pending_.clear(); }

 private:
  std::vector<std::pair<std::size_t, State>> pending_;
};

// The engagements visited during the step being taken, by contact. A redone step visits
// again (the last visit counts); a visit of a contact the accepted step does not hold, or
// holds with another start, was of an attempt that was dropped.
class Engagements {
 public:
  void visit(std::size_t contact, const State& s) {
    for (auto& [index, state] : pending_)
      if (index == contact) {
        state = s;
        return;
      }
    pending_.emplace_back(contact, s);
  }
  // The accepted ones, by time.
  std::vector<std::pair<std::size_t, State>>& accepted(const std::vector<Contact>& contacts) {
    std::erase_if(pending_, [&](const auto& p) {
      return p.first >= contacts.size() || contacts[p.first].tStart != p.second.t;
    });
    std::sort(pending_.begin(), pending_.end(),
              [](const auto& a, const auto& b) { return a.second.t < b.second.t; });
    return pending_;
  }
  void clear() { pending_.clear(); }

 private:
  std::vector<std::pair<std::size_t, State>> pending_;
};

}  // namespace

Landed landOnTimes(Simulator& sim, State& s, const std::vector<double>& times,
                   const std::function<void(std::size_t, const State&)>& atFrame,
                   const std::function<void(const State&)>& afterStep,
                   const EngageVisit& atEngage) {
  Landed r;
  // Frames at the start: the steps land only on times after it.
  while (r.frames < times.size() && times[r.frames] <= s.t) atFrame(r.frames++, s);
  const std::size_t first = r.frames;
  Landings landed;
  sim.setLandingTimes(std::vector<double>(times.begin() + static_cast<long>(first), times.end()),
                      [&](std::size_t k, const State& at) { landed.visit(first + k, at); });
  Engagements engaged;
  if (atEngage)
    sim.setEventVisitor([&](const StopEvent& e, const State& at) {
      if (e.kind == StopEvent::Kind::Engage) engaged.visit(e.contact, at);
      return false;  // seen, not paused
    });
  while (!sim.finished(s) && r.frames < times.size() && !interrupted()) {
    landed.clear();
    engaged.clear();
    if (!sim.advance(s)) {
      r.ok = false;
      break;
    }
    // Every frame time the step passed was landed on; the step's end stands in for one that
    // was not (never expected: it would be the first step after the time, as before). The
    // step's engagements go between them by time.
    auto& events = engaged.accepted(sim.contacts());
    std::size_t e = 0;
    while (r.frames < times.size() && times[r.frames] <= s.t) {
      for (; e < events.size() && events[e].second.t < times[r.frames]; ++e)
        atEngage(events[e].first, events[e].second);
      const State* at = landed.find(r.frames);
      atFrame(r.frames, at ? *at : s);
      ++r.frames;
    }
    for (; e < events.size(); ++e) atEngage(events[e].first, events[e].second);
    if (afterStep) afterStep(s);
  }
  sim.setLandingTimes({}, nullptr);
  sim.setEventVisitor({});
  r.stopped = interrupted();
  return r;
}

Captured captureFrames(const Dynamics& dyn, Simulator& sim, State& s,
                       const std::vector<double>& times,
                       const std::function<void(double)>& progress, bool events) {
  Captured c;
  c.frames.reserve(times.size());
  // The energy plot samples about 1200 steps over the run, whatever the frames.
  OverlayTrack track;
  auto keep = [&](const State& at, int contact) {
    Frame f;
    f.snap = makeSnapshot(dyn, at, 240);
    // An event's state is not one of the plot's: the frames at the frame times stay as without
    // --events.
    if (contact < 0) track.sample(dyn, at, true);
    f.data = overlayData(dyn, at, track);
    f.contact = contact;
    // At its start the contact is there though the stop's force is still zero (the slider on
    // the boundary within round-off): the frame says so, as `inspect`'s state does.
    if (contact >= 0) {
      const auto joint =
          static_cast<std::size_t>(sim.contacts()[static_cast<std::size_t>(contact)].joint);
      f.data.joints.at(joint).contact = "engaging";
      for (auto& sleeve : f.snap.sleeves)
        if (sleeve.joint == dyn.model().joints[joint].name) sleeve.engaged = true;
    }
    c.frames.push_back(std::move(f));
  };
  const Landed r = landOnTimes(
      sim, s, times, [&](std::size_t, const State& at) { keep(at, -1); },
      [&](const State& after) {
        track.sample(dyn, after);
        if (progress) progress(after.t);
      },
      events ? EngageVisit([&](std::size_t k, const State& at) { keep(at, static_cast<int>(k)); })
             : EngageVisit());
  c.ok = r.ok;
  c.stopped = r.stopped;
  return c;
}

}  // namespace efgsim
