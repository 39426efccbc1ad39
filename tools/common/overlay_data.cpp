#include "tools/common/overlay_data.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/observables.hpp"
#include "render/scene_drawer.hpp"

namespace efgsim {

const char* contactText(int side) {
  return side > 0 ? "engaged at the rail's end" : side < 0 ? "engaged at the rail's start" : "free";
}

// The overlay's cell is narrower than a line of `state`: "engaged at the rail's start" was
// cut to "engaged at the".
const char* overlayContactText(int side) {
  return side > 0 ? "engaged: end" : side < 0 ? "engaged: start" : "free";
}

void OverlayTrack::sample(const Dynamics& dyn, const State& s, bool force) {
  if (!force && s.step % stride_ != 0) return;
  if (!steps_.empty() && steps_.back() == s.step) return;
  const Observables ob = observe(dyn, s);
  const double e = ob.mechanical();
  scale_ = std::max({scale_, std::abs(ob.work), e, std::abs(ob.gravity)});
  energy_.push_back(static_cast<float>(e));
  steps_.push_back(s.step);
  if (energy_.size() >= limit_) {  // keep every other sample, sample half as often
    std::size_t k = 0;
    for (std::size_t i = 0; i < energy_.size(); i += 2, ++k) {
      energy_[k] = energy_[i];
      steps_[k] = steps_[i];
    }
    energy_.resize(k);
    steps_.resize(k);
    stride_ *= 2;
  }
}

void OverlayTrack::truncate(long step, double scale) {
  while (!steps_.empty() && steps_.back() > step) {
    steps_.pop_back();
    energy_.pop_back();
  }
  scale_ = scale;
}

void OverlayTrack::clear() {
  stride_ = 1;
  scale_ = 0.0;
  energy_.clear();
  steps_.clear();
}

void OverlayTrack::assign(long stride, double scale, std::vector<float> energy,
                          std::vector<long> steps) {
  if (stride < 1 || energy.size() != steps.size() || energy.size() >= limit_ || !(scale >= 0.0))
    throw std::invalid_argument("inconsistent energy history");
  stride_ = stride;
  scale_ = scale;
  energy_ = std::move(energy);
  steps_ = std::move(steps);
}

render::OverlayData overlayData(const Dynamics& dyn, const State& s, const OverlayTrack& track) {
  const Model& model = dyn.model();
  const Observables ob = observe(dyn, s);
  render::OverlayData d;
  d.t = s.t;
  d.step = s.step;
  d.kinetic = ob.kinetic;
  d.strain = ob.elastic();
  d.stop = ob.stop;
  d.work = ob.work;
  d.total = ob.total();
  d.hasGravity = ob.hasGravity;
  d.gravity = ob.gravity;
  const double scale =
      std::max({track.scale(), std::abs(ob.work), ob.mechanical(), std::abs(ob.gravity)});
  d.drift = scale > 0.0 ? d.total / scale : 0.0;
  for (std::size_t k = 0; k < ob.joints.size(); ++k) {
    const auto& j = ob.joints[k];
    d.joints.push_back({model.joints[k].name, j.xi, j.xiDot, j.residual, j.stopForce,
                        overlayContactText(dyn.stopSide(static_cast<int>(k), s.q))});
  }
  for (const Drive& dr : model.drives)
    d.drives.push_back({dr.name,
                        dr.component == 0   ? "u"
                        : dr.component == 1 ? "v"
                                            : "phi",
                        dr.profile.rate(s.t)});
  for (std::size_t i = 0; i < model.beams.size(); ++i)
    d.legend.emplace_back(model.beams[i].name, render::beamColor(i));
  d.energyHistory = track.energy();
  return d;
}

}  // namespace efgsim
