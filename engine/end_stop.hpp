#pragma once
// The end stop of a translational joint (paper Sec. 6.3): within the gap g of either rail end a
// spring k acts on the sliding coordinate xi. With s = x_B^N + xi the slider's material
// coordinate on the rail N (length L_N):
//   f_stop = k (g - s) for s < g,  -k (s - (L_N - g)) for s > L_N - g,  0 between;
//   E_stop = f_stop^2 / (2 k),  omega_stop = sqrt(k (M(q)^-1)_xixi).
// Also here: the exact flow of xi under the spring alone (the impulse split) and the log of
// engagements. How the simulator integrates an engaged stop: docs/joint-dynamics.md.
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "engine/model.hpp"

namespace efgsim {

// One engagement of an end stop. With the constant-step integrator its start, deepest point and
// end are located inside the step to round-off (events, docs/joint-dynamics.md).
struct Contact {
  int joint = 0;
  int side = 0;                  // +1 the rail's end, -1 its start
  double tStart = 0.0;           // when the slider entered the gap [time]
  double tEnd = -1.0;            // when it left [time]; < 0 while still engaged
  double peakForce = 0.0;        // largest |stop force| = k peakPenetration [force]
  double peakPenetration = 0.0;  // largest depth past the gap's boundary [length]
  double tPeak = -1.0;           // when the depth was largest [time]; < 0 before it is reached
  double impulse = 0.0;          // integral of |stop force| dt so far [force time]
  long step = 0;                 // the base step it began in (the one that ends with s.step = step)
  double omega = 0.0;            // the stop's frequency at the start: sets its sub-steps [rad/time]
};

// The engagements of all joints so far, and per joint its open one.
struct ContactLog {
  std::vector<Contact> contacts;
  std::vector<int> open;  // per joint: index of its open contact, or -1

  // Opens a contact of `joint` at time t unless one is open; returns the open one.
  Contact& begin(int joint, int side, double t, long step = 0);
  void end(int joint, double t);
  // Drops the contacts from index n on (a step that is redone) and reopens what was open.
  void truncate(std::size_t n);
};

// How a step evaluates an end stop's spring: as the slider's position says (Auto), or held in
// one phase over the whole step, the spring continued past the gap's boundary (Start, End) or
// left out (Free), so that the step integrates a smooth field and an event's time is a root of
// a smooth function (docs/joint-dynamics.md, "Contact events").
enum class StopHold : signed char { Auto, Free, Start, End };

class EndStop {
 public:
  EndStop(const Joint& joint, int index, double railLength);

  int xi() const { return xi_; }
  double stiffness() const { return k_; }   // k [force/length]
  double railLength() const { return L_; }  // L_N [length]
  // A depth this small is round-off of the slider's position s in [0, L_N]: 64 ulps of L_N
  // [length]. Located events leave the slider within an eighth of it of the boundary.
  double depthTolerance() const { return 64.0 * 2.220446049250313e-16 * L_; }
  // Engagement boundaries in terms of xi: engaged below first, above second.
  std::pair<double, double> bounds() const { return {gap_ - x0_, L_ - gap_ - x0_}; }

  // +1 engaged at the rail's end, -1 at its start, 0 free.
  int side(const Eigen::VectorXd& q) const;
  // The spring's force on xi (+ pushes s up) [force].
  double force(const Eigen::VectorXd& q) const;
  double force(const Eigen::VectorXd& q, StopHold hold) const;  // held as `hold` says
  // Depth past the boundary of side +1 (the rail's end) or -1 (its start) [length]: > 0 inside
  // the gap, < 0 clear of it.
  double penetration(const Eigen::VectorXd& q, int side) const;
  double energy(const Eigen::VectorXd& q) const;  // E_stop [energy]
  // Signed distance of the slider from the nearer engagement boundary (negative: engaged).
  double clearance(const Eigen::VectorXd& q) const;
  // omega_stop = sqrt(k c) for the compliance c = (M(q)^-1)_xixi [rad/time].
  double frequency(double compliance) const;

  // Exact motion of xi under the spring alone for time h from (xi, u), omega the spring's
  // frequency; records the engagements from time t0 on in `log` if given. Returns whether the
  // stop is engaged at any time in the step.
  bool flow(double t0, double h, double omega, double& xi, double& u, ContactLog* log) const;
  // The engagement between two states of a step (t0, q0) -> (t1, q1): opens, closes and
  // updates the peak force in `log`, the crossing time interpolated linearly.
  void track(double t0, const Eigen::VectorXd& q0, double t1, const Eigen::VectorXd& q1,
             ContactLog& log) const;

 private:
  int index_;   // the joint's index
  int xi_;      // its coordinate
  double k_;    // stiffness [force/length]
  double gap_;  // g [length]
  double x0_;   // x_B^N [length]
  double L_;    // rail length L_N [length]
};

}  // namespace efgsim
