#include "engine/runge_kutta.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace efgsim {
namespace {

const Dynamics& shared(const std::shared_ptr<const Dynamics>& d) {
  if (!d) throw std::invalid_argument("RungeKutta: no dynamics");
  return *d;
}

}  // namespace

const ButcherTable& classicalRk4() {
  static const ButcherTable t{"rk4",
                              4,
                              4,
                              {0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 1, 0},
                              {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6},
                              {0, 0.5, 0.5, 1},
                              {}};
  return t;
}

const ButcherTable& dormandPrince54() {
  // Dormand and Prince (1980), RK5(4)7M; e = b (5th order) - b_hat (4th order).
  static const ButcherTable t = [] {
    ButcherTable d;
    d.name = "dopri5";
    d.stages = 7;
    d.order = 5;
    d.a.assign(49, 0.0);
    const double a[7][7] = {
        {0, 0, 0, 0, 0, 0, 0},
        {1.0 / 5, 0, 0, 0, 0, 0, 0},
        {3.0 / 40, 9.0 / 40, 0, 0, 0, 0, 0},
        {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0, 0, 0},
        {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0, 0, 0},
        {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656, 0, 0},
        {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0}};
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j) d.a[i * 7 + j] = a[i][j];
    d.b = {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0};
    const double bh[7] = {5179.0 / 57600, 0,       7571.0 / 16695, 393.0 / 640, -92097.0 / 339200,
                          187.0 / 2100,   1.0 / 40};
    d.c = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1, 1};
    for (int i = 0; i < 7; ++i) d.e.push_back(d.b[i] - bh[i]);
    return d;
  }();
  return t;
}

bool ButcherTable::firstSameAsLast() const {
  if (stages < 2 || c[stages - 1] != 1.0) return false;
  for (int j = 0; j < stages; ++j)
    if (aij(stages - 1, j) != b[j]) return false;
  return b[stages - 1] == 0.0;
}

RungeKutta::RungeKutta(const ButcherTable& table, std::shared_ptr<const Dynamics> dynamics)
    : table_(table), owner_(std::move(dynamics)), dyn_(shared(owner_)) {
  const int n = dyn_.size();
  kq_.assign(table_.stages, Eigen::VectorXd::Zero(n));
  kv_.assign(table_.stages, Eigen::VectorXd::Zero(n));
  kw_.assign(table_.stages, 0.0);
  q0_ = v0_ = qi_ = vi_ = Eigen::VectorXd::Zero(n);
  ws_ = dyn_.workspace();
  fsal_ = table_.firstSameAsLast();
}

double RungeKutta::step(State& s, double h, double rtol, double atol) {
  const int S = table_.stages;
  // FSAL: this step starts exactly where the last stage was taken (qi_, vi_ still hold it).
  const std::vector<double>& jumps = dyn_.breakpoints();
  const bool reuse = fsal_ && lastValid_ && holds_ == nullptr && s.t == lastT_ &&
                     !std::binary_search(jumps.begin(), jumps.end(), s.t) && s.q == qi_ &&
                     s.qdot == vi_;
  q0_ = s.q;
  v0_ = s.qdot;
  t0_ = s.t;
  w0_ = s.work;
  stopStages_ = 0;
  if (reuse) {
    kq_[0] = kq_[S - 1];
    kv_[0] = kv_[S - 1];
    kw_[0] = kw_[S - 1];
    stopStages_ += lastStops_ != 0;
  }
  for (int i = reuse ? 1 : 0; i < S; ++i) {
    // Stage values q_i = q + h sum_j a_ij kq_j, v_i = v + h sum_j a_ij kv_j.
    qi_ = q0_;
    vi_ = v0_;
    for (int j = 0; j < i; ++j) {
      const double a = table_.aij(i, j);
      if (a == 0.0) continue;
      qi_.noalias() += (h * a) * kq_[j];
      vi_.noalias() += (h * a) * kv_[j];
    }
    // A stage at the start of the step sees loads from the right, one at its end from the left.
    const double c = table_.c[i];
    const int side = c == 0.0 ? +1 : (c == 1.0 ? -1 : 0);
    kq_[i] = vi_;
    int stops = 0;
    kw_[i] = dyn_.acceleration(t0_ + c * h, side, qi_, vi_, kv_[i], ws_, true, &stops, holds_);
    stopStages_ += stops != 0;
    ++rhsEvals_;
    if (i == S - 1) {
      lastValid_ = fsal_ && holds_ == nullptr;
      lastT_ = t0_ + c * h;
      lastStops_ = stops;
    }
  }
  for (int i = 0; i < S; ++i) {
    const double b = table_.b[i];
    if (b == 0.0) continue;
    s.q.noalias() += (h * b) * kq_[i];
    s.qdot.noalias() += (h * b) * kv_[i];
    s.work += h * b * kw_[i];
  }
  s.t = t0_ + h;
  dyn_.imposeDrives(s);  // carried at g(t), never integrated (engine/drive.hpp)
  if (table_.e.empty()) return 0.0;
  // Weighted RMS of the embedded error over q and qdot (Hairer, Norsett and Wanner II.4).
  double sum = 0.0;
  const int n = dyn_.size();
  for (int k = 0; k < n; ++k) {
    double eq = 0.0, ev = 0.0;
    for (int i = 0; i < S; ++i) {
      eq += table_.e[i] * kq_[i][k];
      ev += table_.e[i] * kv_[i][k];
    }
    const double sq = atol + rtol * std::max(std::abs(q0_[k]), std::abs(s.q[k]));
    const double sv = atol + rtol * std::max(std::abs(v0_[k]), std::abs(s.qdot[k]));
    sum += (h * eq / sq) * (h * eq / sq) + (h * ev / sv) * (h * ev / sv);
  }
  return n > 0 ? std::sqrt(sum / (2.0 * n)) : 0.0;
}

void RungeKutta::restore(State& s) {
  lastValid_ = false;
  s.q = q0_;
  s.qdot = v0_;
  s.t = t0_;
  s.work = w0_;
}

}  // namespace efgsim
