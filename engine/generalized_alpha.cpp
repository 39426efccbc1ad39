#include "engine/generalized_alpha.hpp"

#include <algorithm>
#include <cmath>

namespace efgsim {
namespace {

// A correction that raises the error this much over the first is divergence, not a slow start.
constexpr double kDivergence = 1e6;

}  // namespace

AlphaCoefficients alphaCoefficients(double rho) {
  AlphaCoefficients c;
  c.alphaM = (2.0 * rho - 1.0) / (rho + 1.0);
  c.alphaF = rho / (rho + 1.0);
  c.gamma = 0.5 - c.alphaM + c.alphaF;
  const double g = 1.0 - c.alphaM + c.alphaF;
  c.beta = 0.25 * g * g;
  return c;
}

GeneralizedAlpha::GeneralizedAlpha(std::shared_ptr<const Dynamics> dynamics, const SolverSpec& spec)
    : owner_(std::move(dynamics)), dyn_(*owner_) {
  if (!(spec.rhoInf >= 0.0 && spec.rhoInf <= 1.0))
    throw ModelError("solver.rho_inf", "must be in [0, 1]");
  if (dyn_.lagrangeRows() > 0)
    throw ModelError("solver.integrator",
                     "generalized_alpha does not integrate Lagrange-multiplier supports "
                     "(boundary = \"lagrange\"); use boundary = \"modified\" or \"penalty\"");
  c_ = alphaCoefficients(spec.rhoInf);
  tolerance_ = spec.tolerance;
  maxIterations_ = spec.maxIterations;
  full_ = spec.newtonUpdate == SolverSpec::NewtonUpdate::Full;
  const Model& m = dyn_.model();
  double L = 0.0;
  for (const Beam& b : m.beams) L = std::max(L, b.length);
  const int n = dyn_.size();
  const std::vector<char> rotation = dyn_.rotationCoordinates();
  scale_.resize(n);
  for (int i = 0; i < n; ++i) scale_[i] = rotation[static_cast<std::size_t>(i)] ? 1.0 : L;
  floor_ = 1.0 / spec.tEnd;
  ws_ = dyn_.workspace();
  tw_ = dyn_.tangentWorkspace();
  S_ = Eigen::MatrixXd::Zero(n, n);
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(n);
  factoredSides_.assign(m.joints.size(), 0);
  q0_ = v0_ = acc0_ = a0_ = x_ = a1_ = A_ = R_ = MR_ = dx_ = Eigen::VectorXd::Zero(n);
  trial_ = dyn_.initialState();
}

// qdd_n at s: the last step's end evaluation if s is that state (unless a load jumps at s.t:
// then the limit after the jump), else one evaluation. An evaluation and the cache give the
// same bits, so a run restored from a checkpoint continues as it was.
void GeneralizedAlpha::start(const State& s, bool afterJump, Eigen::VectorXd& alpha,
                             NewtonCounts& counts) {
  q0_ = s.q;
  v0_ = s.qdot;
  const bool same =
      cached_ && !afterJump && trial_.t == s.t && trial_.q == s.q && trial_.qdot == s.qdot;
  if (same) {
    acc0_ = A_;
    power0_ = power1_;
  } else {
    power0_ = dyn_.acceleration(s.t, afterJump ? +1 : -1, s.q, s.qdot, acc0_, ws_);
    ++counts.residuals;
  }
  // A start, or a load jump: the method restarts with a = qdd (after the jump; the algorithmic
  // acceleration of the old load would carry its force across the jump).
  if (afterJump || alpha.size() != acc0_.size()) alpha = acc0_;
  a0_ = alpha;
}

// a_{n+1} = ((1 - alpha_f) x + alpha_f qdd_n - alpha_m a_n) / (1 - alpha_m), then the Newmark
// formulas for q, qdot; the drives' coordinates take their values at t1.
void GeneralizedAlpha::kinematics(double h) {
  const double d = 1.0 - c_.alphaM;
  a1_.noalias() = ((1.0 - c_.alphaF) / d) * x_ + (c_.alphaF / d) * acc0_ - (c_.alphaM / d) * a0_;
  trial_.q.noalias() = q0_ + h * v0_ + (h * h * (0.5 - c_.beta)) * a0_ + (h * h * c_.beta) * a1_;
  trial_.qdot.noalias() = v0_ + (h * (1.0 - c_.gamma)) * a0_ + (h * c_.gamma) * a1_;
  dyn_.imposeDrives(trial_);
}

// R = x - A(t1, q, qdot) and its error.
double GeneralizedAlpha::residual(NewtonCounts& counts) {
  power1_ = dyn_.acceleration(trial_.t, -1, trial_.q, trial_.qdot, A_, ws_);
  ++counts.residuals;
  R_ = x_ - A_;
  return relativeError(R_);
}

// What an acceleration error v does to the step's end: the displacement beta' h^2 v against
// the scene's size, and the velocity gamma' h v against the velocities (max_i |qdot_i| /
// scale_i + 1 / t_end, per unit of scale); the larger (NaN-safe: a NaN is returned). Both
// matter: a displacement tolerance alone let the velocity error h v grow as 1 / h.
double GeneralizedAlpha::relativeError(const Eigen::VectorXd& v) const {
  double vmax = 0.0, e = 0.0;
  for (int i = 0; i < v.size(); ++i) vmax = std::max(vmax, std::abs(trial_.qdot[i]) / scale_[i]);
  const double cd = cq_, cv = cv_ / (vmax + floor_);
  for (int i = 0; i < v.size(); ++i) {
    const double r = std::abs(v[i]) / scale_[i] * std::max(cd, cv);
    if (!(r <= e)) e = r;  // keeps a NaN
  }
  return e;
}

// A factor for another step (beyond round-off of h: t1 - t_n differs in its last bits from
// step to step), or for other stop phases, is refreshed; modified Newton also refreshes when an
// iteration contracted the error by less than kSlowContraction.
bool GeneralizedAlpha::needsRefresh(double h, double error, double previous) const {
  if (full_ || !(std::abs(factoredH_ - h) <= 1e-9 * h)) return true;
  for (std::size_t k = 0; k < factoredSides_.size(); ++k)
    if (dyn_.stopSide(static_cast<int>(k), trial_.q) != factoredSides_[k]) return true;
  return !fresh_ && previous > 0.0 && error > kSlowContraction * previous;
}

// S = M(q) + beta' h^2 K(q), factored (LU with partial pivoting: K need not be definite, a
// compressed beam's is not). false if S is singular.
bool GeneralizedAlpha::factorAt(const Eigen::VectorXd& q, double h) {
  const double cK = c_.beta * (1.0 - c_.alphaF) / (1.0 - c_.alphaM) * h * h;
  dyn_.iterationMatrix(q, cK, S_, tw_, ws_);
  lu_.compute(S_);
  factoredH_ = h;
  for (std::size_t k = 0; k < factoredSides_.size(); ++k)
    factoredSides_[k] = dyn_.stopSide(static_cast<int>(k), q);
  const auto u = lu_.matrixLU().diagonal();
  const double big = u.cwiseAbs().maxCoeff();
  for (int i = 0; i < u.size(); ++i)
    if (!(std::abs(u[i]) > 1e-14 * big)) {
      factoredH_ = 0.0;
      return false;
    }
  return true;
}

bool GeneralizedAlpha::refresh(double h, NewtonCounts& counts, TangentPoint& tangent) {
  ++counts.tangents;
  ++counts.factorizations;
  fresh_ = true;
  tangent.q = trial_.q;
  tangent.h = h;
  return factorAt(trial_.q, h);
}

void GeneralizedAlpha::restoreTangent(const TangentPoint& tangent) {
  factoredH_ = 0.0;
  cached_ = false;
  if (tangent.q.size() == dyn_.size() && tangent.h > 0.0) factorAt(tangent.q, tangent.h);
}

// Newton from the predictor x = qdd_n (the constant acceleration): corrections
// (M + beta' h^2 K) dx = -M R until the residual's error is within the tolerance, or the last
// correction's, if it was made with a matrix assembled at that iterate or the iteration is
// contracting (a stale factor's small correction alone says nothing). The second stays
// meaningful where R's round-off (growing as (omega h)^2) does not.
bool GeneralizedAlpha::iterate(double h, NewtonCounts& counts, TangentPoint& tangent) {
  const double d = 1.0 - c_.alphaM;
  cq_ = c_.beta * (1.0 - c_.alphaF) / d * h * h;
  cv_ = c_.gamma * (1.0 - c_.alphaF) / d * h;
  x_ = acc0_;
  fresh_ = false;
  double first = NAN, previous = 0.0;
  correction_ = INFINITY;
  bool freshCorrection = false;
  for (int it = 0;; ++it) {
    kinematics(h);
    const double e = residual(counts);
    // A stale matrix's correction counts once the iteration contracts (below half).
    const bool contracting = freshCorrection || (previous > 0.0 && e <= 0.5 * previous);
    if (e <= tolerance_ || (contracting && correction_ <= tolerance_)) return true;
    if (!std::isfinite(e)) return fails(it, e, "diverged (the state is not finite)");
    if (it == 0) first = e;
    if (e > kDivergence * first) return fails(it, e, "diverged");
    if (it == maxIterations_) return fails(it, e, "did not converge");
    if (needsRefresh(h, e, previous) && !refresh(h, counts, tangent))
      return fails(it, e, "the iteration matrix M + beta' h^2 K is singular");
    previous = e;
    dyn_.massTimes(trial_.q, R_, MR_, ws_);
    dx_.noalias() = lu_.solve(MR_);
    x_ -= dx_;
    correction_ = relativeError(dx_);
    freshCorrection = fresh_;
    fresh_ = full_;
    ++counts.iterations;
  }
}

bool GeneralizedAlpha::fails(int iterations, double error, const char* reason) {
  failure_.t = trial_.t;
  failure_.iterations = iterations;
  failure_.residual = error;
  failure_.correction = correction_;
  failure_.tolerance = tolerance_;
  failure_.reason = reason;
  cached_ = false;
  return false;
}

bool GeneralizedAlpha::step(State& s, double t1, bool afterJump, Eigen::VectorXd& alpha,
                            NewtonCounts& counts, TangentPoint& tangent) {
  const double h = t1 - s.t;
  start(s, afterJump, alpha, counts);
  trial_.t = t1;
  if (!iterate(h, counts, tangent)) return false;
  alpha = a1_;
  s.q = trial_.q;
  s.qdot = trial_.qdot;
  s.work += 0.5 * h * (power0_ + power1_);  // W_ext by the trapezoidal rule
  s.t = t1;
  cached_ = true;
  ++counts.steps;
  return true;
}

}  // namespace efgsim
