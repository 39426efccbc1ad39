#include "engine/end_stop.hpp"

#include <algorithm>
#include <cmath>

namespace efgsim {

Contact& ContactLog::begin(int joint, int side, double t, long step) {
  if (open[joint] < 0) {
    Contact c;
    c.joint = joint;
    c.side = side;
    c.tStart = t;
    c.step = step;
    contacts.push_back(c);
    open[joint] = static_cast<int>(contacts.size()) - 1;
  }
  return contacts[open[joint]];
}

void ContactLog::end(int joint, double t) {
  contacts[open[joint]].tEnd = t;
  open[joint] = -1;
}

void ContactLog::truncate(std::size_t n) {
  contacts.resize(n);
  std::fill(open.begin(), open.end(), -1);
  for (std::size_t k = 0; k < open.size(); ++k)
    for (std::size_t c = 0; c < contacts.size(); ++c)
      if (contacts[c].joint == static_cast<int>(k) && contacts[c].tEnd < 0.0)
        open[k] = static_cast<int>(c);
}

EndStop::EndStop(const Joint& j, int index, double railLength)
    : index_(index),
      xi_(j.xi),
      k_(j.stopStiffness),
      gap_(j.stopGap),
      x0_(j.railX0),
      L_(railLength) {}

int EndStop::side(const Eigen::VectorXd& q) const {
  const double s = x0_ + q[xi_];
  if (s < gap_) return -1;
  if (s > L_ - gap_) return +1;
  return 0;
}

double EndStop::force(const Eigen::VectorXd& q) const {
  const double s = x0_ + q[xi_];
  if (s < gap_) return k_ * (gap_ - s);
  if (s > L_ - gap_) return -k_ * (s - (L_ - gap_));
  return 0.0;
}

double EndStop::force(const Eigen::VectorXd& q, StopHold hold) const {
  switch (hold) {
    case StopHold::Auto:
      return force(q);
    case StopHold::Free:
      return 0.0;
    case StopHold::Start:
      return k_ * penetration(q, -1);
    case StopHold::End:
      return -k_ * penetration(q, +1);
  }
  return 0.0;
}

double EndStop::penetration(const Eigen::VectorXd& q, int side) const {
  const double s = x0_ + q[xi_];
  return side > 0 ? s - (L_ - gap_) : gap_ - s;
}

double EndStop::energy(const Eigen::VectorXd& q) const {
  const double f = force(q);
  return f != 0.0 ? 0.5 * f * f / k_ : 0.0;
}

double EndStop::clearance(const Eigen::VectorXd& q) const {
  const double s = x0_ + q[xi_];
  return std::min(s - gap_, (L_ - gap_) - s);
}

double EndStop::frequency(double compliance) const {
  return std::sqrt(k_ * compliance);
}

// The stop spring alone on xi: xi'' = -omega^2 (xi - lo) below lo, -omega^2 (xi - hi) above
// hi, free in between. Solved exactly piece by piece (harmonic inside the gap, straight lines
// outside), with the entry and exit times of each engagement.
bool EndStop::flow(double t0, double h, double omega, double& xi, double& u,
                   ContactLog* log) const {
  bool engaged = false;
  const auto [lo, hi] = bounds();
  const double twoPi = 2.0 * std::acos(-1.0), pi = 0.5 * twoPi;
  double t = 0.0;
  for (int guard = 0; guard < 64 && t < h; ++guard) {
    const double rest = h - t;
    const bool low = xi < lo || (xi == lo && u < 0.0);
    const bool high = xi > hi || (xi == hi && u > 0.0);
    if (low || high) {
      engaged = true;
      if (!log) return true;
      const double c = low ? lo : hi;
      const double y = xi - c, w = u / omega;
      const double A = std::hypot(y, w);
      double phi = std::atan2(y, w);  // y = A sin(omega tau + phi)
      // engaged while sin < 0 (low, phase in (pi, 2 pi]) or sin > 0 (high, phase in [0, pi))
      if (low && phi <= 0.0) phi += twoPi;
      if (high && phi < 0.0) phi += twoPi;
      const double exitPhase = low ? twoPi : pi;
      const double tExit = (exitPhase - phi) / omega;
      Contact& ct = log->begin(index_, low ? -1 : +1, t0 + t);
      const double peakPhase = low ? 1.5 * pi : 0.5 * pi;
      const double tau = std::min(rest, tExit);
      const double endPhase = phi + omega * tau;
      double pen = std::max(std::abs(y), std::abs(A * std::sin(endPhase)));
      double tPen = std::abs(y) >= pen ? t0 + t : t0 + t + tau;
      if (peakPhase >= phi && peakPhase <= endPhase)
        pen = A, tPen = t0 + t + (peakPhase - phi) / omega;
      if (pen > ct.peakPenetration) {
        ct.peakPenetration = pen;
        ct.peakForce = k_ * pen;
        ct.tPeak = tPen;
      }
      // k |int y| over the piece: y = A sin(omega tau + phi) keeps its sign while engaged.
      ct.impulse += k_ * std::abs(A / omega * (std::cos(phi) - std::cos(endPhase)));
      xi = c + A * std::sin(endPhase);
      u = A * omega * std::cos(endPhase);
      t += tau;
      if (tExit <= rest) {  // leaves the gap inside the step
        xi = c;
        u = (low ? 1.0 : -1.0) * A * omega;
        log->end(index_, t0 + t);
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

void EndStop::track(double t0, const Eigen::VectorXd& q0, double t1, const Eigen::VectorXd& q1,
                    ContactLog& log) const {
  const int sideBefore = side(q0), sideAfter = side(q1);
  // Where the clearance crossed zero inside the step, by linear interpolation.
  const double c0 = clearance(q0), c1 = clearance(q1);
  // Engaged already before the step (a slider that starts inside the gap): from then.
  const double crossing = sideBefore != 0 && sideAfter == sideBefore ? t0
                          : c0 != c1 ? t0 + (t1 - t0) * c0 / (c0 - c1)
                                     : t1;
  // The impulse by the trapezoidal rule on the engaged part; the peak at the states seen.
  const double f0 = std::abs(force(q0)), f1 = std::abs(force(q1));
  auto peak = [&](Contact& c) {
    if (f1 <= c.peakForce) return;
    c.peakForce = f1;
    c.peakPenetration = f1 / k_;
    c.tPeak = t1;
  };
  if (log.open[index_] >= 0) {
    Contact& c = log.contacts[log.open[index_]];
    if (sideAfter == sideBefore) {
      c.impulse += 0.5 * (f0 + f1) * (t1 - t0);
      peak(c);
    } else {
      c.impulse += 0.5 * f0 * (crossing - t0);
      log.end(index_, crossing);
    }
  }
  if (sideAfter != 0 && log.open[index_] < 0) {
    Contact& c = log.begin(index_, sideAfter, crossing);
    c.impulse += 0.5 * ((sideBefore == sideAfter ? f0 : 0.0) + f1) * (t1 - crossing);
    peak(c);
  }
}

}  // namespace efgsim
