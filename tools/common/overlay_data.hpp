#pragma once
// The overlay's numbers for one frame, from a dynamic state: energies and their drift, each
// joint's sliding coordinate, constraint residual and contact, the beam legend. Shared by
// `efgsim render`, `efgsim inspect` and the render benchmark.
#include <cstddef>
#include <vector>

#include "engine/dynamics.hpp"
#include "render/overlay.hpp"

namespace efgsim {

// What the overlay accumulates over a run: the largest energy so far (the drift's scale) and
// the energy history of the plot, at most `limit` samples (every stride-th step; the stride
// doubles when the history is full).
class OverlayTrack {
 public:
  explicit OverlayTrack(std::size_t limit = 1200) : limit_(limit) {}
  // Records state s if its step is due (always when force is set).
  void sample(const Dynamics& dyn, const State& s, bool force = false);
  // Forgets the samples after `step` (stepping back); the scale returns to `scale`.
  void truncate(long step, double scale);
  double scale() const { return scale_; }
  const std::vector<float>& energy() const { return energy_; }
  const std::vector<long>& steps() const { return steps_; }
  long stride() const { return stride_; }
  void clear();
  // Replaces the whole track (a checkpoint); throws std::invalid_argument if inconsistent.
  void assign(long stride, double scale, std::vector<float> energy, std::vector<long> steps);

 private:
  std::size_t limit_;
  long stride_ = 1;
  double scale_ = 0.0;
  std::vector<float> energy_;  // E_kin + E_strain + E_stop (+ E_gravity)
  std::vector<long> steps_;
};

// The overlay data for state s; its drift and plot come from the track (sample s first).
render::OverlayData overlayData(const Dynamics& dyn, const State& s, const OverlayTrack& track);

// "free", "engaged at the rail's end" or "engaged at the rail's start".
const char* contactText(int side);
// The same for the overlay's narrow cell: "free", "engaged: end" or "engaged: start".
const char* overlayContactText(int side);

}  // namespace efgsim
