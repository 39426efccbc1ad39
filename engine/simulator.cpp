#include "engine/simulator.hpp"

#include <algorithm>
#include <vector>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace efgsim {

Simulator::Simulator(const Dynamics& dynamics, const SolverSpec& solver)
    : dyn_(dynamics),
      spec_(solver),
      rk_(solver.integrator == SolverSpec::Integrator::Rk4 ? classicalRk4() : dormandPrince54(),
          dynamics),
      tEnd_(solver.tEnd),
      h_(solver.dt) {
  // A displacement a thousand times the scene's size is a blow-up, not motion.
  double size = 0.0;
  for (const Beam& b : dyn_.model().beams)
    size = std::max({size, b.length, b.start.norm(), b.reference(b.length).norm()});
  blowUp_ = 1e3 * std::max(size, 1e-300);
  last_ = prev_ = start_ = dyn_.initialState();
  ws_ = dyn_.workspace();
  open_.assign(dyn_.model().joints.size(), -1);
  stops_ = dyn_.model().anyStop();
  // Contact records and the impulse split's buffers only where a stop can act.
  if (stops_) contacts_.reserve(1024);
  if (stops_ && spec_.stopIntegration == SolverSpec::StopIntegration::Impulse) {
    a_ = z_ = Eigen::VectorXd::Zero(dyn_.size());
    d0_ = d1_ = f0_ = f1_ = Eigen::VectorXd::Zero(dyn_.model().fullSize);
  }
  if (spec_.autoDt) {
    const double dt = initialLimit().autoStep();
    if (!(dt > 0.0 && std::isfinite(dt)))
      throw ModelError("solver.dt", "dt = \"auto\": the model has no finite stability limit to "
                                    "take the step from; give solver.dt");
    if (spec_.tEnd / dt > 1e10) {
      std::ostringstream m;
      m << "dt = \"auto\" is " << dt << " (highest frequency " << initialLimit().omegaMax
        << " rad/time): more than 1e10 steps to t_end";
      throw ModelError("solver.dt", m.str());
    }
    spec_.dt = dt;
    h_ = dt;
  }
}

const StepLimit& Simulator::initialLimit() const {
  if (!haveLimit0_) {
    limit0_ = stepLimit(dyn_, start_.q, spec_);
    haveLimit0_ = true;
  }
  return limit0_;
}

// The stop spring alone on xi: xi'' = -omega^2 (xi - lo) below lo, -omega^2 (xi - hi) above
// hi, free in between. Solved exactly piece by piece (harmonic inside the gap, straight lines
// outside), with the entry and exit times of each engagement.
bool Simulator::stopFlow(int k, double t0, double h, double omega, double& xi, double& u,
                         bool record) {
  bool engaged = false;
  const auto [lo, hi] = dyn_.stopBounds(k);
  const double K = dyn_.model().joints[k].stopStiffness;
  const double twoPi = 2.0 * std::acos(-1.0), pi = 0.5 * twoPi;
  double t = 0.0;
  for (int guard = 0; guard < 64 && t < h; ++guard) {
    const double rest = h - t;
    const bool low = xi < lo || (xi == lo && u < 0.0);
    const bool high = xi > hi || (xi == hi && u > 0.0);
    if (low || high) {
      engaged = true;
      if (!record) return true;
      const double c = low ? lo : hi;
      const double y = xi - c, w = u / omega;
      const double A = std::hypot(y, w);
      double phi = std::atan2(y, w);  // y = A sin(omega tau + phi)
      // engaged while sin < 0 (low, phase in (pi, 2 pi]) or sin > 0 (high, phase in [0, pi))
      if (low && phi <= 0.0) phi += twoPi;
      if (high && phi < 0.0) phi += twoPi;
      const double exitPhase = low ? twoPi : pi;
      const double tExit = (exitPhase - phi) / omega;
      if (open_[k] < 0) {
        contacts_.push_back({k, low ? -1 : +1, t0 + t, -1.0, 0.0});
        open_[k] = static_cast<int>(contacts_.size()) - 1;
      }
      const double peakPhase = low ? 1.5 * pi : 0.5 * pi;
      const double tau = std::min(rest, tExit);
      const double endPhase = phi + omega * tau;
      double pen = std::max(std::abs(y), std::abs(A * std::sin(endPhase)));
      if (peakPhase >= phi && peakPhase <= endPhase) pen = A;
      Contact& ct = contacts_[open_[k]];
      ct.peakForce = std::max(ct.peakForce, K * pen);
      xi = c + A * std::sin(endPhase);
      u = A * omega * std::cos(endPhase);
      t += tau;
      if (tExit <= rest) {  // leaves the gap inside the step
        xi = c;
        u = (low ? 1.0 : -1.0) * A * omega;
        ct.tEnd = t0 + t;
        open_[k] = -1;
      }
    } else {
      // Free flight to the next boundary, if reached in time.
      double tHit = INFINITY, target = 0.0;
      if (u < 0.0) tHit = (xi - lo) / -u, target = lo;
      if (u > 0.0) tHit = (hi - xi) / u, target = hi;
      if (tHit >= rest) {
        xi += u * rest;
        t = h;
      } else {
        xi = target;
        t += tHit;
      }
    }
  }
  return engaged;
}

// The impulse (multirate) method for a step with an engaged stop: half a kick of the slow
// forces (everything but the stop), the exact flow of the stop spring along
// z = M(q)^-1 e_xi (frozen over the step), half a kick. Second order, and the stiff spring is
// integrated exactly whatever its stiffness (docs/joint-dynamics.md).
bool Simulator::impulseStep(State& s, double target, int k) {
  const double t0 = s.t, h = target - t0;
  dyn_.expand(s.q, d0_, ws_);
  dyn_.externalForce(t0, +1, f0_);
  dyn_.acceleration(t0, +1, s.q, s.qdot, a_, ws_, false);
  rk_.countEvaluations(1);
  s.qdot.noalias() += (0.5 * h) * a_;
  // Fast flow: every coordinate follows xi along z / z_xi.
  dyn_.stopDirection(k, s.q, z_, ws_);
  const int ix = dyn_.model().joints[k].xi;
  const double zx = z_[ix];
  const double omega = std::sqrt(dyn_.model().joints[k].stopStiffness * zx);
  double xi = s.q[ix], u = s.qdot[ix];
  const double xi0 = xi, u0 = u;
  stopFlow(k, t0, h, omega, xi, u, true);
  s.q.noalias() += h * s.qdot;
  s.q.noalias() += ((xi - xi0 - u0 * h) / zx) * z_;
  s.qdot.noalias() += ((u - u0) / zx) * z_;
  s.q[ix] = xi;
  s.qdot[ix] = u;
  dyn_.acceleration(target, -1, s.q, s.qdot, a_, ws_, false);
  rk_.countEvaluations(1);
  s.qdot.noalias() += (0.5 * h) * a_;
  // External work by the trapezoidal rule on the displacement increment.
  dyn_.expand(s.q, d1_, ws_);
  dyn_.externalForce(target, -1, f1_);
  s.work += 0.5 * (f0_ + f1_).dot(d1_ - d0_);
  s.t = target;
  ++substeps_;
  return true;
}

// The slider will reach a stop within this step if its clearance is below what it travels.
bool Simulator::stopsNear(const State& s, double h) const {
  const auto& joints = dyn_.model().joints;
  for (std::size_t k = 0; k < joints.size(); ++k) {
    if (!joints[k].stop) continue;
    const double c = dyn_.stopClearance(static_cast<int>(k), s.q);
    if (c < 2.0 * std::abs(s.qdot[joints[k].xi]) * h) return true;
  }
  return false;
}

void Simulator::trackContacts(const State& before, const State& after) {
  const auto& joints = dyn_.model().joints;
  for (std::size_t k = 0; k < joints.size(); ++k) {
    if (!joints[k].stop) continue;
    const int j = static_cast<int>(k);
    const int sideBefore = dyn_.stopSide(j, before.q), sideAfter = dyn_.stopSide(j, after.q);
    // Where the clearance crossed zero inside the step, by linear interpolation.
    const double c0 = dyn_.stopClearance(j, before.q), c1 = dyn_.stopClearance(j, after.q);
    // Engaged already before the step (a slider that starts inside the gap): from then.
    const double crossing =
        sideBefore != 0 && sideAfter == sideBefore ? before.t
        : c0 != c1 ? before.t + (after.t - before.t) * c0 / (c0 - c1)
                   : after.t;
    if (sideBefore != sideAfter && open_[k] >= 0) {
      contacts_[open_[k]].tEnd = crossing;
      open_[k] = -1;
    }
    if (sideAfter != 0 && open_[k] < 0) {
      contacts_.push_back({j, sideAfter, crossing, -1.0, 0.0});
      open_[k] = static_cast<int>(contacts_.size()) - 1;
    }
    if (open_[k] >= 0) {
      Contact& c = contacts_[open_[k]];
      c.peakForce = std::max(c.peakForce, std::abs(dyn_.stopForce(j, after.q)));
    }
  }
}

void Simulator::rk4To(State& s, double target, int pieces) {
  const double t0 = s.t, h = (target - t0) / pieces;
  const bool track = stops_;
  for (int p = 1; p <= pieces; ++p) {
    const double end = p == pieces ? target : t0 + p * h;
    double bp = nextBreakpoint(s.t);
    while (bp < end) {
      if (track) prev_.q = s.q, prev_.t = s.t;
      rk_.step(s, bp - s.t);
      s.t = bp;
      if (track) trackContacts(prev_, s);
      if (!landing_.empty()) visitLandings(s);
      bp = nextBreakpoint(s.t);
    }
    if (track) prev_.q = s.q, prev_.t = s.t;
    rk_.step(s, end - s.t);
    s.t = end;
    if (track) trackContacts(prev_, s);
    if (!landing_.empty()) visitLandings(s);
    if (pieces > 1) ++substeps_;
  }
}

double Simulator::nextBreakpoint(double t) const {
  const auto& bp = dyn_.breakpoints();
  const auto it = std::upper_bound(bp.begin(), bp.end(), t);
  double next = it == bp.end() ? INFINITY : *it;
  if (nextLanding_ < landing_.size()) {
    const auto jt = std::upper_bound(landing_.begin() + static_cast<long>(nextLanding_), landing_.end(), t);
    if (jt != landing_.end()) next = std::min(next, *jt);
  }
  return next;
}

void Simulator::setLandingTimes(std::vector<double> times,
                                std::function<void(std::size_t, const State&)> visit) {
  std::sort(times.begin(), times.end());
  landing_ = std::move(times);
  visit_ = std::move(visit);
  nextLanding_ = 0;
}

void Simulator::visitLandings(const State& s) {
  while (nextLanding_ < landing_.size() && landing_[nextLanding_] <= s.t) {
    if (landing_[nextLanding_] == s.t && visit_) visit_(nextLanding_, s);
    ++nextLanding_;
  }
}

bool Simulator::finite(const State& s) const {
  return s.q.allFinite() && s.qdot.allFinite() && std::isfinite(s.work) &&
         (s.q.size() == 0 || s.q.cwiseAbs().maxCoeff() < blowUp_);
}

double Simulator::stableStep(const State& s) const { return stepLimit(dyn_, s.q, spec_).limit(); }

// A blown-up state gives no useful tangent, so the suggestion comes from where the run
// started: the automatic step there, or half the step that failed if that was no larger (an
// automatic step fails where omega_max rose along the run more than kAutoStepSafety allows).
bool Simulator::fail(State& s, const std::string& why, bool stepHint) {
  s.t = last_.t;
  s.q = last_.q;
  s.qdot = last_.qdot;
  s.work = last_.work;
  s.step = last_.step;
  failure_.t = s.t;
  failure_.step = s.step;
  failure_.suggestedDt = NAN;
  std::ostringstream m;
  m << why << " after step " << s.step << " at t = " << s.t;
  if (stepHint) {
    const StepLimit& l = initialLimit();
    failure_.suggestedDt = spec_.dt > l.autoStep() ? l.autoStep() : 0.5 * spec_.dt;
    if (std::isfinite(l.limit()))
      m << "; the " << (l.verlet ? "impulse split's" : "RK4") << " stability limit at t = "
        << start_.t << " is dt = " << l.limit() << " (highest frequency " << l.omegaMax
        << " rad/time), the step was " << spec_.dt << (spec_.autoDt ? " (auto)" : "");
    if (std::isfinite(failure_.suggestedDt))
      m << "; try solver.dt = " << failure_.suggestedDt;
  }
  failure_.message = m.str();
  return false;
}

void Simulator::save(SimulatorMemo& m) const {
  m.h = h_;
  m.tBase = tBase_;
  m.stepBase = stepBase_;
  m.rejected = rejected_;
  m.substeps = substeps_;
  m.rhsEvaluations = rk_.rhsEvaluations();
  m.started = started_;
  m.energy0 = energy0_;
  m.maxWork = maxWork_;
  m.startWork = start_.work;
  m.contacts = contacts_;
  m.open = open_;
}

void Simulator::restore(const SimulatorMemo& m) {
  if (m.open.size() != open_.size())
    throw std::invalid_argument("simulator memo: " + std::to_string(m.open.size()) +
                                " joints, the model has " + std::to_string(open_.size()));
  for (std::size_t k = 0; k < m.open.size(); ++k)
    if (m.open[k] < -1 || m.open[k] >= static_cast<int>(m.contacts.size()))
      throw std::invalid_argument("simulator memo: open contact index out of range");
  for (const Contact& c : m.contacts)
    if (c.joint < 0 || c.joint >= static_cast<int>(open_.size()))
      throw std::invalid_argument("simulator memo: contact of a joint the model lacks");
  h_ = m.h;
  tBase_ = m.tBase;
  stepBase_ = m.stepBase;
  rejected_ = m.rejected;
  substeps_ = m.substeps;
  rk_.setEvaluations(m.rhsEvaluations);
  started_ = m.started;
  energy0_ = m.energy0;
  maxWork_ = m.maxWork;
  start_.work = m.startWork;
  contacts_ = m.contacts;
  open_ = m.open;
}

int Simulator::offRail(const State& s) const {
  const auto& joints = dyn_.model().joints;
  for (std::size_t k = 0; k < joints.size(); ++k) {
    if (joints[k].stop) continue;  // the stop's spring holds it; the rail is continued linearly
    const double L = dyn_.model().beams[joints[k].rail].length;
    const double x = joints[k].railX0 + s.q[joints[k].xi];
    if (x < -1e-9 * L || x > L * (1.0 + 1e-9)) return static_cast<int>(k);
  }
  return -1;
}

bool Simulator::advance(State& s) {
  if (!started_) {
    // A limit computed before the start at another configuration is recomputed on demand;
    // the automatic step keeps the one it was taken from.
    if (haveLimit0_ && !spec_.autoDt && s.q != start_.q) haveLimit0_ = false;
    start_.t = s.t;
    start_.q = s.q;
    start_.qdot = s.qdot;
    start_.work = s.work;
    started_ = true;
    energy0_ = dyn_.mechanicalEnergy(s.q, s.qdot, ws_);
    maxWork_ = 0.0;
  }
  last_.t = s.t;
  last_.q = s.q;
  last_.qdot = s.qdot;
  last_.work = s.work;
  last_.step = s.step;
  if (spec_.integrator == SolverSpec::Integrator::Rk4) {
    // Step n ends at (n + 1) dt exactly (no accumulated round-off in t); a load jump inside
    // the step splits it so that the impulse is integrated exactly.
    const double target =
        std::min(tEnd_, tBase_ + static_cast<double>(s.step + 1 - stepBase_) * spec_.dt);
    // An engaged (or imminent) end stop is integrated in sub-steps sized from its frequency;
    // a step that ends engaged without them is redone with them (docs/joint-dynamics.md).
    auto pieces = [&] {
      const double omega = dyn_.stopFrequency(s.q, ws_);
      return static_cast<int>(std::clamp(std::ceil((target - s.t) * omega / kStopStepFactor), 1.0, 1e6));
    };
    const auto& joints = dyn_.model().joints;
    // The impulse split handles one joint near its stop and no load jump inside the step.
    auto integrateEngaged = [&] {
      int near = -1, count = 0;
      for (std::size_t k = 0; k < joints.size(); ++k)
        if (joints[k].stop && dyn_.stopClearance(static_cast<int>(k), s.q) <
                                  2.0 * std::abs(s.qdot[joints[k].xi]) * (target - s.t) + 1e-300) {
          near = static_cast<int>(k);
          ++count;
        }
      if (spec_.stopIntegration == SolverSpec::StopIntegration::Impulse && count == 1 &&
          !(nextBreakpoint(s.t) < target)) {
        impulseStep(s, target, near);
        if (!landing_.empty()) visitLandings(s);
      } else {
        rk4To(s, target, pieces());
      }
    };
    const std::size_t landingBefore = nextLanding_;
    if (stops_ && stopsNear(s, target - s.t)) {
      integrateEngaged();
    } else {
      const std::size_t contactsBefore = contacts_.size();
      const long hitsBefore = rk_.stopHits();
      rk4To(s, target, 1);
      // Redo with sub-steps if a stop acted anywhere in the step: in one of its stages (the
      // slider accelerated into the gap although its speed did not predict it), at a split
      // inside it (a contact was recorded), or engaged at its end.
      bool engaged = stops_ && (rk_.stopHits() != hitsBefore || contacts_.size() != contactsBefore);
      for (std::size_t k = 0; k < joints.size() && stops_; ++k)
        engaged = engaged || (joints[k].stop && dyn_.stopSide(static_cast<int>(k), s.q) != 0);
      if (engaged && !joints.empty()) {
        s.t = last_.t;
        s.q = last_.q;
        s.qdot = last_.qdot;
        s.work = last_.work;
        contacts_.resize(contactsBefore);
        nextLanding_ = landingBefore;
        std::fill(open_.begin(), open_.end(), -1);
        for (std::size_t k = 0; k < joints.size(); ++k)
          for (std::size_t c = 0; c < contacts_.size(); ++c)
            if (contacts_[c].joint == static_cast<int>(k) && contacts_[c].tEnd < 0.0)
              open_[k] = static_cast<int>(c);
        integrateEngaged();
      }
    }
  } else {
    // Adaptive: standard controller h_new = h * clamp(0.9 err^(-1/5), 0.2, 5).
    while (true) {
      double h = std::min({h_, tEnd_ - s.t, nextBreakpoint(s.t) - s.t});
      prev_.q = s.q;
      prev_.t = s.t;
      const double err = rk_.step(s, h, spec_.rtol, spec_.atol);
      const double factor = err > 0.0 ? std::clamp(0.9 * std::pow(err, -0.2), 0.2, 5.0) : 5.0;
      if (err <= 1.0 && finite(s)) {
        if (std::abs(s.t - tEnd_) <= 1e-12 * std::max(1.0, tEnd_)) s.t = tEnd_;
        h_ = h * factor;
        if (stops_) trackContacts(prev_, s);
        if (!landing_.empty()) visitLandings(s);
        break;
      }
      rk_.restore(s);
      ++rejected_;
      h_ = h * (finite(s) ? factor : 0.2);
      if (h_ < 1e-14 * std::max(1.0, s.t)) return fail(s, "the adaptive step size underflowed");
    }
  }
  ++s.step;
  if (!finite(s))
    return fail(s, s.q.allFinite() && s.qdot.allFinite() ? "the state blew up" : "NaN in the state");
  // The joint (Eq. 26) holds on the rail only: without an end stop, a slider that passes a
  // rail's end has left the model (beyond the ends the rail's shape is only continued).
  if (const int k = offRail(s); k >= 0) {
    const Joint& j = dyn_.model().joints[k];
    const Beam& N = dyn_.model().beams[j.rail];
    const double x = j.railX0 + s.q[j.xi];
    std::ostringstream m;
    const double past = x < 0.0 ? -x : x - N.length;
    m << "joint '" << j.name << "': the slider left its rail '" << N.name << "', " << past
      << " past its " << (x < 0.0 ? "start" : "end") << " (s = " << std::setprecision(12) << x
      << " of [0, " << N.length << "]); the joint has no end stop ([joint.end_stop])"
      << std::setprecision(6);
    return fail(s, m.str(), false);
  }
  // An instability need not show in the displacements: in a mechanism whose motion is bounded
  // the energy of a growing high mode saturates in place. Exact motion keeps E - W_ext
  // constant and RK4 within its limit only dissipates; creating more energy than the run was
  // given is a blow-up.
  if (s.step % kEnergyCheckSteps == 0 || finished(s)) {
    const double work = s.work - start_.work;
    maxWork_ = std::max(maxWork_, std::abs(work));
    const double created = dyn_.mechanicalEnergy(s.q, s.qdot, ws_) - work - energy0_;
    if (created > 0.0 && created > energy0_ + maxWork_) {
      std::ostringstream m;
      m << "energy was created: E_kin + E_strain + E_stop - W_ext grew by " << created
        << ", more than all the energy put in (" << energy0_ + maxWork_ << ")";
      return fail(s, m.str());
    }
  }
  return true;
}

}  // namespace efgsim
