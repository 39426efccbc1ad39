#include "engine/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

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
  last_ = dyn_.initialState();
}

double Simulator::nextBreakpoint(double t) const {
  const auto& bp = dyn_.breakpoints();
  const auto it = std::upper_bound(bp.begin(), bp.end(), t);
  return it == bp.end() ? INFINITY : *it;
}

bool Simulator::finite(const State& s) const {
  return s.q.allFinite() && s.qdot.allFinite() && std::isfinite(s.work) &&
         (s.q.size() == 0 || s.q.cwiseAbs().maxCoeff() < blowUp_);
}

double Simulator::stableStep(const State& s) const {
  const double lambda = dyn_.maxEigenvalue(s.q);
  return lambda > 0.0 ? 2.785 / std::sqrt(lambda) : INFINITY;
}

bool Simulator::fail(State& s, const std::string& why) {
  s.t = last_.t;
  s.q = last_.q;
  s.qdot = last_.qdot;
  s.work = last_.work;
  s.step = last_.step;
  failure_.t = s.t;
  failure_.step = s.step;
  failure_.suggestedDt = 0.5 * stableStep(s);
  std::ostringstream m;
  m << why << " after step " << s.step << " at t = " << s.t;
  if (std::isfinite(failure_.suggestedDt))
    m << "; the RK4 stability limit there is about dt = " << 2.0 * failure_.suggestedDt
      << ", try solver.dt = " << failure_.suggestedDt;
  failure_.message = m.str();
  return false;
}

bool Simulator::advance(State& s) {
  last_.t = s.t;
  last_.q = s.q;
  last_.qdot = s.qdot;
  last_.work = s.work;
  last_.step = s.step;
  if (spec_.integrator == SolverSpec::Integrator::Rk4) {
    // Step n ends at (n + 1) dt exactly (no accumulated round-off in t); a load jump inside
    // the step splits it so that the impulse is integrated exactly.
    const double target = std::min(tEnd_, static_cast<double>(s.step + 1) * spec_.dt);
    double bp = nextBreakpoint(s.t);
    while (bp < target) {
      rk_.step(s, bp - s.t);
      s.t = bp;
      bp = nextBreakpoint(s.t);
    }
    rk_.step(s, target - s.t);
    s.t = target;
  } else {
    // Adaptive: standard controller h_new = h * clamp(0.9 err^(-1/5), 0.2, 5).
    while (true) {
      double h = std::min({h_, tEnd_ - s.t, nextBreakpoint(s.t) - s.t});
      const double err = rk_.step(s, h, spec_.rtol, spec_.atol);
      const double factor = err > 0.0 ? std::clamp(0.9 * std::pow(err, -0.2), 0.2, 5.0) : 5.0;
      if (err <= 1.0 && finite(s)) {
        if (std::abs(s.t - tEnd_) <= 1e-12 * std::max(1.0, tEnd_)) s.t = tEnd_;
        h_ = h * factor;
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
  return true;
}

}  // namespace efgsim
