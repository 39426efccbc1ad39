#include "engine/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "engine/load_scale.hpp"

namespace efgsim {
namespace {

const Dynamics& shared(const std::shared_ptr<const Dynamics>& d) {
  if (!d) throw std::invalid_argument("Simulator: no dynamics");
  return *d;
}

}  // namespace

Simulator::Simulator(Dynamics&& dynamics, const SolverSpec& solver)
    : Simulator(std::make_shared<const Dynamics>(std::move(dynamics)), solver) {}

Simulator::Simulator(std::shared_ptr<const Dynamics> dynamics, const SolverSpec& solver)
    : owner_(std::move(dynamics)),
      dyn_(shared(owner_)),
      spec_(solver),
      rk_(solver.integrator == SolverSpec::Integrator::Rk4 ? classicalRk4() : dormandPrince54(),
          owner_) {
  memo_.h = solver.dt;
  if (solver.integrator == SolverSpec::Integrator::GeneralizedAlpha) {
    if (solver.autoDt)
      throw ModelError("solver.dt",
                       "dt = \"auto\" is a fraction of the explicit integrators' stability "
                       "limit; generalized_alpha has none: give solver.dt");
    alpha_ = std::make_unique<GeneralizedAlpha>(owner_, solver);
  }
  // A displacement a thousand times the scene's size is a blow-up, not motion.
  double size = 0.0;
  for (const Beam& b : dyn_.model().beams)
    size = std::max({size, b.length, b.start.norm(), b.reference(b.length).norm()});
  blowUp_ = 1e3 * std::max(size, 1e-300);
  last_ = prev_ = start_ = ev0_ = trial_ = dyn_.initialState();
  holds_.assign(dyn_.model().joints.size(), StopHold::Auto);
  ws_ = dyn_.workspace();
  memo_.open.assign(dyn_.model().joints.size(), -1);
  stops_ = dyn_.model().anyStop();
  // Contact records and the impulse split's buffers only where a stop can act.
  if (stops_) memo_.contacts.reserve(1024);
  if (stops_ && spec_.stopIntegration == SolverSpec::StopIntegration::Impulse) {
    a_ = z_ = Eigen::VectorXd::Zero(dyn_.size());
    d0_ = d1_ = f0_ = f1_ = Eigen::VectorXd::Zero(dyn_.model().fullSize);
  }
  if (spec_.autoDt) {
    const double dt = initialLimit().autoStep();
    if (!(dt > 0.0 && std::isfinite(dt)))
      throw ModelError("solver.dt",
                       "dt = \"auto\": the model has no finite stability limit to "
                       "take the step from; give solver.dt");
    if (spec_.tEnd / dt > 1e10) {
      std::ostringstream m;
      m << "dt = \"auto\" is " << dt << " (highest frequency " << initialLimit().omegaMax
        << " rad/time): more than 1e10 steps to t_end";
      throw ModelError("solver.dt", m.str());
    }
    spec_.dt = dt;
    memo_.h = dt;
  }
}

const StepLimit& Simulator::initialLimit() const {
  if (!haveLimit0_) {
    limit0_ = stepLimit(dyn_, start_.q, spec_);
    haveLimit0_ = true;
  }
  return limit0_;
}

double Simulator::stableStep(const State& s) const {
  return stepLimit(dyn_, s.q, spec_).limit();
}

// The step, as a list of stages: the reference for the energy check (first step only), the
// integration (constant RK4 with its end-stop handling, or the adaptive pair), the checks.
bool Simulator::advance(State& s) {
  if (!memo_.started) begin(s);
  copy(s, last_);
  const std::size_t contacts = memo_.contacts.size();
  if (alpha_) {
    if (!implicitStep(s)) return false;
  } else if (spec_.integrator == SolverSpec::Integrator::Rk4) {
    if (!constantStep(s)) return checkStep(s);  // paused at an event inside the step
  } else if (!adaptiveStep(s)) {
    return false;
  }
  ++s.step;
  for (std::size_t c = contacts; c < memo_.contacts.size(); ++c)  // recorded without a step
    if (memo_.contacts[c].step == 0) memo_.contacts[c].step = s.step;
  return checkStep(s);
}

void Simulator::begin(const State& s) {
  // A limit computed before the start at another configuration is recomputed on demand;
  // the automatic step keeps the one it was taken from.
  if (haveLimit0_ && !spec_.autoDt && s.q != start_.q) haveLimit0_ = false;
  start_.t = s.t;
  start_.q = s.q;
  start_.qdot = s.qdot;
  memo_.startWork = s.work;
  memo_.started = true;
  memo_.energy0 = dyn_.mechanicalEnergy(s.q, s.qdot, ws_);
  if (dyn_.hasGravity()) memo_.energy0 += dyn_.gravityEnergyOf(ws_.full);
  memo_.maxWork = 0.0;
  allowance_ = energyAllowance();  // here, once: a step allocates nothing
}

// Step n ends at (n + 1) dt exactly (no accumulated round-off in t).
double Simulator::stepTarget(const State& s) const {
  return std::min(spec_.tEnd,
                  memo_.tBase + static_cast<double>(s.step + 1 - memo_.stepBase) * spec_.dt);
}

// The constant RK4 step. A load jump inside it splits it (rk4To). Where end stops exist, the
// step is integrated in pieces that end at each contact event (eventStep, the default), or with
// the impulse option by integrateNearStops where a stop acts or can act; a plain step in which
// a stop acted after all (in a stage, at a split inside it, or at its end) is undone and
// integrated that way (docs/joint-dynamics.md, "End stops").
bool Simulator::constantStep(State& s) {
  const double target = stepTarget(s);
  if (stops_ && spec_.stopIntegration == SolverSpec::StopIntegration::Substeps)
    return eventStep(s, target);
  int joint = -1;
  if (stops_ && stopsNear(s, target - s.t, joint) > 0) {
    integrateNearStops(s, target);
    return true;
  }
  const std::size_t landingBefore = nextLanding_, contactsBefore = memo_.contacts.size();
  const bool stageInStop = rk4To(s, target, 1);
  if (!stops_) return true;
  bool engaged = stageInStop || memo_.contacts.size() != contactsBefore;
  for (int k = 0; k < static_cast<int>(dyn_.model().joints.size()); ++k)
    engaged = engaged || dyn_.stopSide(k, s.q) != 0;
  if (!engaged) return true;
  copy(last_, s);
  memo_.truncate(contactsBefore);
  nextLanding_ = landingBefore;
  integrateNearStops(s, target);
  return true;
}

// The slider can reach its stop within h if its clearance is at most twice what it travels
// (the same test decides whether a step is integrated near the stops and which joint the
// impulse split resolves).
int Simulator::stopsNear(const State& s, double h, int& joint) const {
  int count = 0;
  for (int k = 0; k < static_cast<int>(dyn_.model().joints.size()); ++k) {
    const EndStop* stop = dyn_.endStop(k);
    if (stop && stop->clearance(s.q) <= 2.0 * std::abs(s.qdot[stop->xi()]) * h) {
      joint = k;
      ++count;
    }
  }
  return count;
}

// Sub-steps sized from the stop's frequency, or the impulse split (one joint near its stop and
// no load jump inside the step).
void Simulator::integrateNearStops(State& s, double target) {
  int joint = -1;
  const int count = stopsNear(s, target - s.t, joint);
  if (spec_.stopIntegration == SolverSpec::StopIntegration::Impulse && count == 1 &&
      !(nextBreakpoint(s.t) < target)) {
    impulseStep(s, target, joint);
    if (!landing_.empty()) visitLandings(s);
  } else {
    rk4To(s, target, stopPieces(s, target));
  }
}

// n equal sub-steps with omega_stop dt / n <= kStopStepFactor.
int Simulator::stopPieces(const State& s, double target) {
  const double omega = dyn_.stopFrequency(s.q, ws_);
  return static_cast<int>(
      std::clamp(std::ceil((target - s.t) * omega / kStopStepFactor), 1.0, 1e6));
}

bool Simulator::rk4To(State& s, double target, int pieces) {
  const double t0 = s.t, h = (target - t0) / pieces;
  bool stageInStop = false;
  auto stepTo = [&](double end) {
    if (stops_) prev_.q = s.q, prev_.t = s.t;
    rk_.step(s, end - s.t);
    s.t = end;
    stageInStop = stageInStop || rk_.stopStages() > 0;
    if (stops_) trackContacts(prev_, s);
    if (!landing_.empty()) visitLandings(s);
  };
  for (int p = 1; p <= pieces; ++p) {
    const double end = p == pieces ? target : t0 + p * h;
    for (double bp = nextBreakpoint(s.t); bp < end; bp = nextBreakpoint(s.t)) stepTo(bp);
    stepTo(end);
    if (pieces > 1) ++memo_.substeps;
  }
  return stageInStop;
}

// The impulse (multirate) method for a step with an engaged stop: half a kick of the slow
// forces (everything but the stop), the exact flow of the stop spring along
// z = M(q)^-1 e_xi (frozen over the step), half a kick. Second order, and the stiff spring is
// integrated exactly whatever its stiffness (docs/joint-dynamics.md, "The impulse option").
void Simulator::impulseStep(State& s, double target, int k) {
  const double t0 = s.t, h = target - t0;
  const EndStop& stop = *dyn_.endStop(k);
  dyn_.expand(s.q, d0_, ws_);
  dyn_.externalForce(t0, +1, f0_);
  dyn_.acceleration(t0, +1, s.q, s.qdot, a_, ws_, false);
  rk_.countEvaluations(1);
  s.qdot.noalias() += (0.5 * h) * a_;
  const double driveWork0 = driveWorkEstimate(s.t, target);
  // Fast flow: every coordinate follows xi along z / z_xi.
  const int ix = stop.xi();
  dyn_.inverseMassColumn(ix, s.q, z_, ws_);
  const double zx = z_[ix];
  const double omega = stop.frequency(zx);
  double xi = s.q[ix], u = s.qdot[ix];
  const double xi0 = xi, u0 = u;
  stop.flow(t0, h, omega, xi, u, &memo_);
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
  s.work += driveWork0 + driveWorkEstimate(t0, target);  // the drives' by the trapezoidal rule
  s.t = target;
  dyn_.imposeDrives(s);
  ++memo_.substeps;
}

double Simulator::driveWorkEstimate(double t0, double t1) const {
  double w = 0.0;
  const std::vector<Drive>& drives = dyn_.model().drives;
  for (std::size_t i = 0; i < drives.size(); ++i)
    w += 0.5 * ws_.driveReaction[i] * (drives[i].profile.value(t1) - drives[i].profile.value(t0));
  return w;
}

void Simulator::copy(const State& from, State& to) {
  to.t = from.t;
  to.q = from.q;
  to.qdot = from.qdot;
  to.work = from.work;
  to.step = from.step;
}

void Simulator::trackContacts(const State& before, const State& after) {
  for (int k = 0; k < static_cast<int>(dyn_.model().joints.size()); ++k)
    if (const EndStop* stop = dyn_.endStop(k))
      stop->track(before.t, before.q, after.t, after.q, memo_);
}

// Generalized-alpha to the next point of the step grid, split at load jumps and landing times
// (at a jump the method restarts: the acceleration at the step's start is taken after it).
// End stops act inside the implicit step (their springs are in its iteration matrix); a step
// in which a stop engages or releases is cut where it does (implicitPiece), so that no step
// integrates the spring's kink.
bool Simulator::implicitStep(State& s) {
  const double target = stepTarget(s);
  // The algorithmic acceleration belongs to the state at alphaT; any other state starts
  // afresh (a = qdd).
  if (memo_.alphaT != s.t || memo_.alphaAcc.size() != s.q.size()) memo_.alphaAcc.resize(0);
  for (double next = nextBreakpoint(s.t); next < target; next = nextBreakpoint(s.t))
    if (!implicitPiece(s, next)) return newtonFailed(s);
  return implicitPiece(s, target) || newtonFailed(s);
}

// One implicit step to `end`, or, if an end stop's phase changes in it, steps to each change
// (located on the cubic Hermite interpolant of the penetration, then refined by secant steps
// on the step's length) and on to `end`.
bool Simulator::implicitPiece(State& s, double end, int depth) {
  const auto& bp = dyn_.breakpoints();
  for (int cuts = 0;; ++cuts) {
    copy(s, ev0_);
    alphaSave_ = memo_.alphaAcc;
    const bool jump = std::binary_search(bp.begin(), bp.end(), s.t);
    if (!alpha_->step(s, end, jump, memo_.alphaAcc, memo_.newton, memo_.alphaTangent)) {
      // Newton failed (s is the step's start): two halves, down to dt / 2^step_halvings.
      if (depth >= spec_.stepHalvings) return false;
      memo_.alphaAcc = alphaSave_;
      ++memo_.newton.halvings;
      const double mid = s.t + 0.5 * (end - s.t);
      return implicitPiece(s, mid, depth + 1) && implicitPiece(s, end, depth + 1);
    }
    double tau = end - ev0_.t;
    if (stops_ && cuts < kMaxImplicitCuts && !locatePhaseChange(ev0_, s, jump, tau)) return false;
    memo_.alphaT = s.t;
    if (stops_) trackContacts(ev0_, s);
    if (!landing_.empty()) visitLandings(s);
    if (s.t >= end) return true;
  }
}

// After a step a -> b: if a stop's phase differs between them, redoes the step from a to the
// earliest change (b becomes the state there). false only if a redone step fails.
bool Simulator::locatePhaseChange(const State& a, State& b, bool jump, double& tau) {
  const double h = b.t - a.t;
  double theta = 2.0;
  int sd = 0, xi = 0;
  for (int k = 0; k < static_cast<int>(dyn_.model().joints.size()); ++k) {
    const EndStop* stop = dyn_.endStop(k);
    if (!stop) continue;
    const int s0 = stop->side(a.q), s1 = stop->side(b.q);
    if (s0 == s1) continue;
    const int side = s1 != 0 ? s1 : s0;  // the boundary crossed
    const double g0 = stop->penetration(a.q, side), g1 = stop->penetration(b.q, side);
    const double d0 = side * a.qdot[stop->xi()] * h, d1 = side * b.qdot[stop->xi()] * h;
    const double th = hermiteRoot(g0, g1, d0, d1);
    if (th < theta) theta = th, sd = side, xi = k;
  }
  // A change at the step's very start is the one just located: the step stands.
  if (theta > 1.0 || theta * h <= 1e-9 * spec_.dt) return true;
  const EndStop& stop = *dyn_.endStop(xi);
  const double g0 = stop.penetration(a.q, sd);
  double lo = 0.0, hi = h, glo = g0, ghi = stop.penetration(b.q, sd);
  tau = theta * h;
  for (int it = 0; it < 4; ++it) {
    copy(a, b);
    b.t = a.t;
    memo_.alphaAcc = alphaSave_;
    if (!alpha_->step(b, a.t + tau, jump, memo_.alphaAcc, memo_.newton, memo_.alphaTangent))
      return false;
    const double g = stop.penetration(b.q, sd);
    if (std::abs(g) <= stop.depthTolerance()) break;
    ((g > 0.0) == (ghi > 0.0) ? hi : lo) = tau;
    ((g > 0.0) == (ghi > 0.0) ? ghi : glo) = g;
    tau = lo + (hi - lo) * glo / (glo - ghi);  // secant in the bracket
  }
  return true;
}

// The root in (0, 1] of the cubic Hermite interpolant with values g0, g1 and derivatives
// d0, d1 (per unit of the interval), where g0 and g1 differ in sign; 2 if none (bisection).
double Simulator::hermiteRoot(double g0, double g1, double d0, double d1) {
  if ((g0 > 0.0) == (g1 > 0.0)) return 2.0;
  auto H = [&](double x) {
    const double x2 = x * x, x3 = x2 * x;
    return (2 * x3 - 3 * x2 + 1) * g0 + (x3 - 2 * x2 + x) * d0 + (-2 * x3 + 3 * x2) * g1 +
           (x3 - x2) * d1;
  };
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    ((H(mid) > 0.0) == (g0 > 0.0) ? lo : hi) = mid;
  }
  return hi;
}

// Where Newton gave up, what it reached, and half the step to try.
bool Simulator::newtonFailed(State& s) {
  const NewtonFailure& f = alpha_->failure();
  std::ostringstream m;
  m << "generalized-alpha: Newton " << f.reason << " in the step to t = " << std::setprecision(12)
    << f.t << std::setprecision(6) << " (iteration " << f.iterations << ": residual " << f.residual
    << ", last correction " << f.correction << ", against solver.tolerance = " << f.tolerance
    << "; both as the displacement against the scene's size or the velocity against the "
       "velocities they make at the step's end)";
  if (spec_.stepHalvings > 0)
    m << "; the step was halved " << spec_.stepHalvings << " times (solver.step_halvings)";
  fail(s, m.str(), Hint::None);
  failure_.suggestedDt = 0.5 * spec_.dt;
  m.str("");
  m << "; try solver.dt = " << failure_.suggestedDt << " (the step was " << spec_.dt
    << "), or raise solver.max_iterations = " << spec_.maxIterations;
  failure_.message += m.str();
  return false;
}

std::string Simulator::integratorName() const {
  return alpha_ ? "generalized-alpha" : rk_.table().name;
}

// Adaptive: standard controller h_new = h * clamp(0.9 err^(-1/5), 0.2, 5).
bool Simulator::adaptiveStep(State& s) {
  while (true) {
    const double next = nextBreakpoint(s.t);
    const double h = std::min({memo_.h, spec_.tEnd - s.t, next - s.t});
    prev_.q = s.q;
    prev_.t = s.t;
    const double err = rk_.step(s, h, spec_.rtol, spec_.atol);
    const double factor = err > 0.0 ? std::clamp(0.9 * std::pow(err, -0.2), 0.2, 5.0) : 5.0;
    if (err <= 1.0 && finite(s)) {
      if (std::abs(s.t - spec_.tEnd) <= 1e-12 * std::max(1.0, spec_.tEnd)) s.t = spec_.tEnd;
      // A step cut at the next landing or jump ends on it: t0 + (T - t0) can miss T by a
      // rounding when h > t0, and a landing time missed is never visited. Only with landing
      // times set (render, study), so that `efgsim run`'s steps stay bit for bit as they were.
      if (!landing_.empty() && h == next - prev_.t) s.t = next;
      memo_.h = h * factor;
      if (stops_) trackContacts(prev_, s);
      if (!landing_.empty()) visitLandings(s);
      return true;
    }
    rk_.restore(s);
    ++memo_.rejected;
    memo_.h = h * (finite(s) ? factor : 0.2);
    if (memo_.h < 1e-14 * std::max(1.0, s.t)) {
      std::ostringstream m;
      m << "the adaptive step size underflowed (h = " << memo_.h << ")";
      return fail(s, m.str(), Hint::Tolerances);
    }
  }
}

// After the step: the state is finite and bounded, every slider is on its rail, and the run
// has not created energy. An instability need not show in the displacements: in a mechanism
// whose motion is bounded the energy of a growing high mode saturates in place. Exact motion
// keeps E - W_ext constant and RK4 within its limit only dissipates; creating more energy than
// the run was given is a blow-up.
bool Simulator::checkStep(State& s) {
  if (!finite(s))
    return fail(s,
                s.q.allFinite() && s.qdot.allFinite() ? "the state blew up" : "NaN in the state");
  if (const std::string m = offRail(s); !m.empty()) return fail(s, m, Hint::None);
  if (s.step % kEnergyCheckSteps == 0 || finished(s)) {
    const double work = s.work - memo_.startWork;
    double energy = dyn_.mechanicalEnergy(s.q, s.qdot, ws_), putIn = std::abs(work);
    // Gravity is a potential (docs/mechanisms.md): E_gravity is in the energy, and the work
    // the weight did since the reference configuration, |E_gravity|, is energy put in.
    if (dyn_.hasGravity()) {
      const double eg = dyn_.gravityEnergyOf(ws_.full);
      energy += eg;
      putIn += std::abs(eg);
    }
    memo_.maxWork = std::max(memo_.maxWork, putIn);
    const double created = energy - work - memo_.energy0;
    // A drive's ramp puts in energy that grows as a high power of t: in its first steps RK4's
    // truncation error exceeds it at a scale no blow-up has (1e-12 of the drives' kinetic
    // energy scale, Dynamics::driveEnergyScale), which is ignored.
    if (created > 0.0 && created > allowance_ * (memo_.energy0 + memo_.maxWork) &&
        created > 1e-12 * dyn_.driveEnergyScale()) {
      std::ostringstream m;
      m << "energy was created: E_kin + E_strain + E_stop"
        << (dyn_.hasGravity() ? " + E_gravity" : "") << " - W_ext grew by " << created
        << ", more than all the energy put in (" << memo_.energy0 + memo_.maxWork << ")";
      return fail(s, m.str());
    }
  }
  return true;
}

// What the energy check allows beyond the energy put in, as a factor of it: 1, but for
// generalized-alpha with rho_inf < 1, whose velocity overshoots in the first step by up to
// O(omega h) times a stiff mode's amplitude (a mode excited at omega h >> 1 gains energy
// ~ (omega h)^2 once, then decays at the spectral radius; docs/stability.md): 1 + (omega_max
// dt)^2 there. A blow-up grows without bound and passes any such factor.
double Simulator::energyAllowance() const {
  if (!alpha_ || spec_.rhoInf >= 1.0) return 1.0;
  const double wh = initialLimit().omegaMax * spec_.dt;
  return std::isfinite(wh) ? 1.0 + wh * wh : 1.0;
}

// The joint (Eq. 26) holds on the rail only: a slider that passes a rail's end has left the
// model (beyond the ends the rail's shape is only continued linearly). A compressed end stop
// may carry it past the end by kStopOvershoot L_N at most; a stop too soft for that is a
// failure too, not a run that goes on along the continued rail.
std::string Simulator::offRail(const State& s) const {
  for (const Joint& j : dyn_.model().joints) {
    const Beam& N = dyn_.model().beams[j.rail];
    const double x = j.railX0 + s.q[j.xi];
    const double tol = j.stop ? kStopOvershoot : 1e-9;
    if (!(x < -tol * N.length || x > N.length * (1.0 + tol))) continue;
    std::ostringstream m;
    const double past = x < 0.0 ? -x : x - N.length;
    m << "joint '" << j.name << "': the slider left its rail '" << N.name << "', " << past
      << " past its " << (x < 0.0 ? "start" : "end") << " (s = " << std::setprecision(12) << x
      << " of [0, " << N.length << "]); ";
    if (j.stop)
      m << std::setprecision(6) << "its end stop (k = " << j.stopStiffness
        << ") is too soft to hold it within " << kStopOvershoot
        << " of the rail's length of the end (joint." << j.name << ".end_stop.stiffness)";
    else
      m << "the joint has no end stop ([joint.end_stop])";
    return m.str();
  }
  return "";
}

bool Simulator::finite(const State& s) const {
  return s.q.allFinite() && s.qdot.allFinite() && std::isfinite(s.work) &&
         (s.q.size() == 0 || s.q.cwiseAbs().maxCoeff() < blowUp_);
}

// A blown-up state gives no useful tangent, so the suggestion comes from where the run
// started: the automatic step there, or half the step that failed if that was no larger (an
// automatic step fails where omega_max rose along the run more than kAutoStepSafety allows).
bool Simulator::fail(State& s, const std::string& why, Hint hint) {
  copy(last_, s);
  failure_.t = s.t;
  failure_.step = s.step;
  failure_.suggestedDt = NAN;
  std::ostringstream m;
  m << why << " after step " << s.step << " at t = " << s.t;
  if (hint == Hint::StepSize && !alpha_ && stepWellInsideLimit(s)) {
    m << loadsAdvice(s);
  } else if (hint == Hint::StepSize) {
    const StepLimit& l = initialLimit();
    failure_.suggestedDt = spec_.dt > l.autoStep() ? l.autoStep() : 0.5 * spec_.dt;
    m << stepAdvice();
  }
  if (hint == Hint::Tolerances) m << toleranceAdvice();
  failure_.message = m.str();
  return false;
}

// An explicit constant step at most kAutoStepSafety of the stability limit both where the run
// started and at the last good state s: the step is then not the likely cause of a blow-up.
// Both limits must be estimates (a finite, positive highest frequency): StepLimit::limit() is
// infinite for a NaN or zero frequency, which says nothing about the step.
bool Simulator::stepWellInsideLimit(const State& s) const {
  if (spec_.integrator != SolverSpec::Integrator::Rk4) return false;
  const StepLimit here = stepLimit(dyn_, s.q, spec_), there = initialLimit();
  const auto estimated = [](const StepLimit& l) {
    return std::isfinite(l.omegaMax) && l.omegaMax > 0.0 && std::isfinite(l.limit());
  };
  if (!estimated(here) || !estimated(there)) return false;
  return spec_.dt <= kAutoStepSafety * std::min(here.limit(), there.limit());
}

// The step was well inside its limit (stepWellInsideLimit): the loads or the model are out of
// range. Names the load that pulls hardest for its beam's stiffness (engine/load_scale.hpp)
// and the energy put in; no step is suggested (a smaller one blows up the same way).
std::string Simulator::loadsAdvice(const State& s) const {
  const double here = stepLimit(dyn_, s.q, spec_).limit(), there = initialLimit().limit();
  std::ostringstream m;
  const auto ratio = [&](double limit) {
    std::ostringstream r;
    r << std::setprecision(3) << spec_.dt / limit;
    return r.str();
  };
  m << "; the step dt = " << spec_.dt << (spec_.autoDt ? " (auto)" : "") << " was " << ratio(there)
    << " of the " << (initialLimit().verlet ? "impulse split's" : "RK4")
    << " stability limit at t = " << start_.t << " (dt = " << there << ")";
  if (s.t != start_.t) m << " and " << ratio(here) << " of it at t = " << s.t;
  m << ", so the step is not the likely cause: the loads or the model are out of range";
  if (const auto l = largestLoad(dyn_.model(), s.t))
    m << "; the largest load, " << l->key << " (" << l->component << " " << l->value
      << " at t = " << s.t << "), would turn a cantilever of beam '" << l->beam << "' by "
      << l->rotation << " rad in linear statics";
  else
    m << "; no load acts at t = " << s.t;
  m << "; the energy put in by t = " << s.t << " is " << s.work - memo_.startWork
    << " (the energy at the start " << memo_.energy0 << ")";
  return m.str();
}

// The adaptive pair's step is what its error estimate allows at (rtol, atol), bounded by the
// stability of the highest frequency; no fixed step to suggest.
std::string Simulator::toleranceAdvice() const {
  std::ostringstream m;
  m << "; the " << table().name
    << " error estimate could not be met at solver.rtol = " << spec_.rtol
    << ", solver.atol = " << spec_.atol << ": loosen them";
  const double omega = initialLimit().omegaMax;
  if (std::isfinite(omega) && omega > 0.0)
    m << ", or the system is too stiff for an explicit pair (highest frequency " << omega
      << " rad/time at t = " << start_.t << ")";
  return m.str();
}

std::string Simulator::stepAdvice() const {
  const StepLimit& l = initialLimit();
  std::ostringstream m;
  if (std::isfinite(l.limit()))
    m << "; the " << (l.verlet ? "impulse split's" : "RK4")
      << " stability limit at t = " << start_.t << " is dt = " << l.limit()
      << " (highest frequency " << l.omegaMax << " rad/time), the step was " << spec_.dt
      << (spec_.autoDt ? " (auto)" : "");
  if (std::isfinite(failure_.suggestedDt)) m << "; try solver.dt = " << failure_.suggestedDt;
  return m.str();
}

double Simulator::nextBreakpoint(double t) const {
  const auto& bp = dyn_.breakpoints();
  const auto it = std::upper_bound(bp.begin(), bp.end(), t);
  double next = it == bp.end() ? INFINITY : *it;
  if (nextLanding_ < landing_.size()) {
    const auto jt =
        std::upper_bound(landing_.begin() + static_cast<long>(nextLanding_), landing_.end(), t);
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

void Simulator::save(SimulatorMemo& m) const {
  m = memo_;
  m.rhsEvaluations = rk_.rhsEvaluations();
}

void Simulator::restore(const SimulatorMemo& m) {
  const std::size_t joints = memo_.open.size();
  if (m.open.size() != joints)
    throw std::invalid_argument("simulator memo: " + std::to_string(m.open.size()) +
                                " joints, the model has " + std::to_string(joints));
  for (std::size_t k = 0; k < m.open.size(); ++k)
    if (m.open[k] < -1 || m.open[k] >= static_cast<int>(m.contacts.size()))
      throw std::invalid_argument("simulator memo: open contact index out of range");
  for (const Contact& c : m.contacts)
    if (c.joint < 0 || c.joint >= static_cast<int>(joints))
      throw std::invalid_argument("simulator memo: contact of a joint the model lacks");
  memo_ = m;
  // The log grows inside steps: room for more contacts than restored (amortized otherwise).
  if (stops_) memo_.contacts.reserve(std::max<std::size_t>(1024, 2 * m.contacts.size()));
  rk_.setEvaluations(m.rhsEvaluations);
  if (alpha_) alpha_->restoreTangent(memo_.alphaTangent);
  if (memo_.started) allowance_ = energyAllowance();  // begin() is not run again
}

}  // namespace efgsim
