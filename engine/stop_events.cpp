// Contact events of the end stops in the constant RK4 step (docs/joint-dynamics.md, "Contact
// events"). A base step [t, T] is integrated in pieces. Each piece holds every stop in its phase
// over the whole piece (free, or engaged at one end with the spring continued past the gap's
// boundary), so that it integrates a smooth field and is as accurate as a step without stops.
// After each piece the events in it are found on the cubic Hermite interpolant of the slider's
// coordinate xi (values and speeds at both ends: it shows an engagement that begins and ends
// inside the piece), and the earliest is located by integrating the piece again from its start
// with the piece's length tau as the unknown (regula falsi, Illinois variant, inside a bracket):
//   engagement  g(tau) = 0 with g = -p going down   (p the depth past the boundary [length])
//   peak        dp/dt(tau) = 0 going down           (the largest stop force k p)
//   release     p(tau) = 0 going down
// The piece then ends at the event and the next one starts there, in the new phase. While a
// stop is engaged the pieces are sub-steps with omega_stop h <= kEngagedStepFactor. The base step
// always ends on its grid point T, so histories, frames and studies keep their times.
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/simulator.hpp"

namespace efgsim {

// An event found in a piece of length h, before it is located: the earliest time it can
// happen is in [a, b] (time from the piece's start), `guess` from the interpolant.
struct Simulator::PendingEvent {
  StopEvent::Kind kind = StopEvent::Kind::Engage;
  int joint = -1;
  int side = 0;
  double a = 0.0, b = 0.0, guess = 0.0;
  double slope = 0.0;  // the interpolant's df/dtau at the guess (< 0) [per time]
};

namespace {

// The cubic Hermite interpolant on s in [0, 1] of a function with values f0, f1 and
// derivatives (times the piece's length) m0, m1 at the ends: H(s) = ((A s + B) s + C) s + D.
struct Hermite {
  double A, B, C, D;
  Hermite(double f0, double m0, double f1, double m1)
      : A(2.0 * f0 + m0 - 2.0 * f1 + m1), B(-3.0 * f0 - 2.0 * m0 + 3.0 * f1 - m1), C(m0), D(f0) {}
  double operator()(double s) const { return ((A * s + B) * s + C) * s + D; }
  double slope(double s) const { return (3.0 * A * s + 2.0 * B) * s + C; }
  double curvature(double s) const { return 6.0 * A * s + 2.0 * B; }
  // Roots of the slope inside (0, 1), sorted; returns how many (0, 1 or 2).
  int turningPoints(double out[2]) const {
    int n = 0;
    const double a = 3.0 * A, b = 2.0 * B, c = C;
    auto keep = [&](double s) {
      if (s > 0.0 && s < 1.0) out[n++] = s;
    };
    if (a == 0.0) {
      if (b != 0.0) keep(-c / b);
    } else {
      const double disc = b * b - 4.0 * a * c;
      if (disc >= 0.0) {
        // The numerically stable pair of roots.
        const double r = -0.5 * (b + std::copysign(std::sqrt(disc), b));
        if (r != 0.0) keep(c / r);
        keep(r / a);
      }
    }
    if (n == 2 && out[0] > out[1]) std::swap(out[0], out[1]);
    return n;
  }
};

// The first interval [sa, sb] of [0, 1] on which the interpolant is monotone and goes from
// above zero to zero or below, and the crossing in it (bisection on the cubic); false if none.
bool firstDownCrossing(const Hermite& H, double& sa, double& sb, double& root) {
  double turns[2];
  const int n = H.turningPoints(turns);
  double knots[4] = {0.0, 0.0, 0.0, 1.0};
  for (int i = 0; i < n; ++i) knots[1 + i] = turns[i];
  knots[1 + n] = 1.0;
  for (int i = 0; i <= n; ++i) {
    const double lo = knots[i], hi = knots[i + 1];
    if (!(H(lo) > 0.0 && H(hi) <= 0.0)) continue;
    double x0 = lo, x1 = hi;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (x0 + x1);
      (H(mid) > 0.0 ? x0 : x1) = mid;
    }
    sa = lo, sb = hi, root = x1;
    return true;
  }
  return false;
}

}  // namespace

// The constant step where end stops can act: pieces to the grid point, each ending at the
// earliest event in it. Returns false if a visitor paused the run at an event.
bool Simulator::eventStep(State& s, double target) {
  struct Unhold {  // the other integrations evaluate the stops as their positions say
    RungeKutta& rk;
    ~Unhold() { rk.holdStops(nullptr); }
  } unhold{rk_};
  rk_.holdStops(holds_.data());
  reconcileContacts(s);
  bool firstPiece = true;
  while (s.t < target) {
    const double end = pieceEnd(s, target);
    copy(s, ev0_);
    rk_.step(s, end - s.t);
    s.t = end;
    if (!firstPiece) ++memo_.substeps;
    firstPiece = false;
    PendingEvent ev;
    const bool event = findEvent(ev0_, s, ev) && locateEvent(ev, s);
    accumulateContacts(ev0_, s);
    const bool pause = event && applyEvent(ev, s);
    if (!landing_.empty()) visitLandings(s);
    if (pause) return false;
  }
  return true;
}

// A state whose stops disagree with the log (the run's start inside a gap, a stiffness or gap
// changed by `set`): the log follows the position. Also sets the holds from the log.
void Simulator::reconcileContacts(const State& s) {
  for (int k = 0; k < static_cast<int>(holds_.size()); ++k) {
    const EndStop* stop = dyn_.endStop(k);
    if (!stop) continue;
    const int open = memo_.open[static_cast<std::size_t>(k)];
    const int side = stop->side(s.q);
    if (open < 0 && side != 0 && stop->penetration(s.q, side) > stop->depthTolerance()) {
      Contact& c = memo_.begin(k, side, s.t, s.step + 1);
      c.omega = dyn_.stopFrequency(k, s.q, ws_);
    } else if (open >= 0 && !(memo_.contacts[open].omega > 0.0)) {
      // A contact recorded without its frequency (the impulse option, the adaptive pair).
      memo_.contacts[open].omega = dyn_.stopFrequency(k, s.q, ws_);
    }
    if (open >= 0 && stop->penetration(s.q, memo_.contacts[open].side) < -stop->depthTolerance()) {
      memo_.end(k, s.t);
    }
  }
  setHolds();
}

void Simulator::setHolds() {
  for (std::size_t k = 0; k < holds_.size(); ++k) {
    const int open = memo_.open[k];
    holds_[k] = open < 0                        ? StopHold::Free
                : memo_.contacts[open].side > 0 ? StopHold::End
                                                : StopHold::Start;
  }
}

// The next piece ends at the grid point, a load jump or landing time, or one sub-step of an
// engaged stop (omega_stop h = kEngagedStepFactor, omega_stop at the engagement), whichever is
// first.
double Simulator::pieceEnd(const State& s, double target) const {
  double end = std::min(target, nextBreakpoint(s.t));
  for (const int open : memo_.open) {
    const double omega = open < 0 ? 0.0 : memo_.contacts[static_cast<std::size_t>(open)].omega;
    if (omega > 0.0) end = std::min(end, s.t + kEngagedStepFactor / omega);
  }
  return end;
}

// The earliest event of the piece a -> b on the interpolants: engagement of a free stop at
// either end, the peak or the release of an engaged one.
bool Simulator::findEvent(const State& a, const State& b, PendingEvent& ev) const {
  const double h = b.t - a.t;
  bool found = false;
  auto consider = [&](StopEvent::Kind kind, int k, int side, double sa, double sb, double root,
                      double slope) {
    if (found && root * h >= ev.guess) return;
    // The event the piece starts at, located within round-off, is not found again.
    if (a.t == lastEvent_.t && k == lastEvent_.joint && kind == lastEvent_.kind) return;
    ev = {kind, k, side, sa * h, sb * h, root * h, slope / h};
    found = true;
  };
  for (int k = 0; k < static_cast<int>(holds_.size()); ++k) {
    const EndStop* stop = dyn_.endStop(k);
    if (!stop) continue;
    const int ix = stop->xi();
    const StopHold hold = holds_[static_cast<std::size_t>(k)];
    double sa = 0.0, sb = 0.0, root = 0.0;
    if (hold == StopHold::Free) {
      for (const int side : {-1, +1}) {
        // g = -p, dg/dt = -side xidot.
        const Hermite g(-stop->penetration(a.q, side), -side * h * a.qdot[ix],
                        -stop->penetration(b.q, side), -side * h * b.qdot[ix]);
        if (firstDownCrossing(g, sa, sb, root))
          consider(StopEvent::Kind::Engage, k, side, sa, sb, root, g.slope(root));
      }
      continue;
    }
    const int side = hold == StopHold::End ? +1 : -1;
    const double v0 = side * a.qdot[ix], v1 = side * b.qdot[ix];  // dp/dt at the ends
    const Hermite p(stop->penetration(a.q, side), h * v0, stop->penetration(b.q, side), h * v1);
    if (v0 > 0.0 && v1 <= 0.0) {
      // dp/dt goes down through zero: the guess where the interpolant's slope does.
      double turns[2];
      const int n = p.turningPoints(turns);
      double guess = v0 / (v0 - v1);
      for (int i = 0; i < n; ++i)
        if (p.curvature(turns[i]) < 0.0) {  // the interpolant's maximum
          guess = turns[i];
          break;
        }
      consider(StopEvent::Kind::Peak, k, side, 0.0, 1.0, guess, p.curvature(guess) / h);
    }
    if (firstDownCrossing(p, sa, sb, root))
      consider(StopEvent::Kind::Release, k, side, sa, sb, root, p.slope(root));
  }
  return found;
}

// The function whose root is the event, at state x: it goes from > 0 to <= 0 at the event.
double Simulator::eventFunction(const PendingEvent& ev, const State& x) const {
  const EndStop& stop = *dyn_.endStop(ev.joint);
  switch (ev.kind) {
    case StopEvent::Kind::Engage:
      return -stop.penetration(x.q, ev.side);
    case StopEvent::Kind::Release:
      return stop.penetration(x.q, ev.side);
    case StopEvent::Kind::Peak:
      return ev.side * x.qdot[stop.xi()];
  }
  return 0.0;
}

// Locates ev by integrating the piece from ev0_ with length tau: secant iterations from the
// interpolant's root (its slope gives the first secant), kept inside the bracket [a, b]
// (f(a) > 0 >= f(b)), until |f| is round-off (EndStop::depthTolerance for a depth, 1e-12 of
// the slider's speed for the peak) or tau stops changing. On success s is the state there.
// False if the real motion does not cross (the interpolant did, by its error): s is kept.
bool Simulator::locateEvent(const PendingEvent& ev, State& s) {
  const double h = s.t - ev0_.t;
  auto at = [&](double tau) {
    copy(ev0_, trial_);
    rk_.step(trial_, tau);
    trial_.t = ev0_.t + tau;
    ++memo_.substeps;
    return eventFunction(ev, trial_);
  };
  double a = ev.a, b = ev.b;
  double fa = a == 0.0 ? eventFunction(ev, ev0_) : at(a);
  if (!(fa > 0.0) && a != 0.0) a = 0.0, fa = eventFunction(ev, ev0_);
  double fb = b == h ? eventFunction(ev, s) : at(b);
  if (!(fa > 0.0) || fb > 0.0) return false;
  const EndStop& stop = *dyn_.endStop(ev.joint);
  const double tol =
      ev.kind == StopEvent::Kind::Peak
          ? 1e-12 * std::max(std::abs(ev0_.qdot[stop.xi()]), std::abs(s.qdot[stop.xi()]))
          : 0.125 * stop.depthTolerance();
  if (std::abs(fb) <= tol) {  // at b already (an event on the piece's end)
    if (b != h) copy(trial_, s);
    return true;
  }
  double tau = ev.guess > a && ev.guess < b ? ev.guess : 0.5 * (a + b);
  double f = at(tau), slope = ev.slope;
  for (int it = 0; it < 64 && std::abs(f) > tol; ++it) {
    (f > 0.0 ? a : b) = tau;
    double next = slope < 0.0 ? tau - f / slope : 0.5 * (a + b);
    if (!(next > a && next < b)) next = 0.5 * (a + b);
    const double t = ev0_.t + tau;
    if (std::abs(next - tau) <= 2.0 * (std::nextafter(t, INFINITY) - t)) break;
    const double fNext = at(next);
    slope = (fNext - f) / (next - tau);
    tau = next, f = fNext;
  }
  copy(trial_, s);
  return true;
}

// The impulse k int p dt of each engaged stop over the piece a -> b (p cubic Hermite: exact to
// the piece's order) and its deepest point so far.
void Simulator::accumulateContacts(const State& a, const State& b) {
  const double h = b.t - a.t;
  for (int k = 0; k < static_cast<int>(holds_.size()); ++k) {
    const int open = memo_.open[static_cast<std::size_t>(k)];
    if (open < 0) continue;
    const EndStop& stop = *dyn_.endStop(k);
    Contact& c = memo_.contacts[static_cast<std::size_t>(open)];
    const double p0 = stop.penetration(a.q, c.side), p1 = stop.penetration(b.q, c.side);
    const double v0 = c.side * a.qdot[stop.xi()], v1 = c.side * b.qdot[stop.xi()];
    c.impulse += stop.stiffness() * (0.5 * h * (p0 + p1) + h * h * (v0 - v1) / 12.0);
    if (p1 > c.peakPenetration) {
      c.peakPenetration = p1;
      c.peakForce = stop.stiffness() * p1;
      c.tPeak = b.t;
    }
  }
}

// Records the located event in the log, sets the phases of the next piece and calls the
// visitor; returns whether it paused the run.
bool Simulator::applyEvent(const PendingEvent& ev, const State& s) {
  const auto k = static_cast<std::size_t>(ev.joint);
  const EndStop& stop = *dyn_.endStop(ev.joint);
  lastEvent_ = {s.t, ev.joint, ev.kind};
  if (ev.kind == StopEvent::Kind::Engage) {
    memo_.begin(ev.joint, ev.side, s.t, s.step + 1).omega = dyn_.stopFrequency(ev.joint, s.q, ws_);
  }
  const auto index = static_cast<std::size_t>(memo_.open[k]);
  if (ev.kind == StopEvent::Kind::Peak) {
    Contact& c = memo_.contacts[index];
    const double p = stop.penetration(s.q, ev.side);
    if (p >= c.peakPenetration) {
      c.peakPenetration = p;
      c.peakForce = stop.stiffness() * p;
      c.tPeak = s.t;
    }
  }
  if (ev.kind == StopEvent::Kind::Release) memo_.end(ev.joint, s.t);
  setHolds();
  return onEvent_ && onEvent_(StopEvent{ev.kind, index}, s);
}

}  // namespace efgsim
