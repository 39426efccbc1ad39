#pragma once
// Explicit Runge-Kutta methods as Butcher tables plus one generic loop for the second-order
// system qdot = v, vdot = a(t, q, v), with the external work W as an extra component
// (dW/dt = f_ext . v) so that the energy balance E_kin + E_strain - W_ext is integrated too.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "engine/dynamics.hpp"

namespace efgsim {

struct ButcherTable {
  std::string name;
  int stages = 0;
  int order = 0;          // order of the propagated solution
  std::vector<double> a;  // stages x stages, row-major, strictly lower
  std::vector<double> b;  // weights of the propagated solution
  std::vector<double> c;  // nodes
  std::vector<double> e;  // b - b_hat of the embedded estimate (empty: none)
  double aij(int i, int j) const { return a[i * stages + j]; }
  // The last stage is at c = 1 with the weights b (it is f at the step's result).
  bool firstSameAsLast() const;
};

const ButcherTable& classicalRk4();     // the paper's integrator
const ButcherTable& dormandPrince54();  // 5th order with an embedded 4th-order estimate

class RungeKutta {
 public:
  // Shares the Dynamics: it can never outlive it. `table` is one of the static tables above.
  // std::invalid_argument if `dynamics` is null.
  RungeKutta(const ButcherTable& table, std::shared_ptr<const Dynamics> dynamics);

  // One step of size h from `s` in place: t, q, qdot, work advance; s.step is not touched.
  // Returns the weighted RMS error estimate (0 without an embedded pair). No allocation.
  double step(State& s, double h, double rtol = 0.0, double atol = 0.0);
  // Undo the last step (the adaptive controller rejects steps).
  void restore(State& s);

  long rhsEvaluations() const { return rhsEvals_; }
  void countEvaluations(long n) { rhsEvals_ += n; }  // evaluations made outside the loop
  void setEvaluations(long n) { rhsEvals_ = n; }     // restoring a checkpoint
  const ButcherTable& table() const { return table_; }
  // The number of stages of the last step in which an end stop pushed (an end state clear of
  // the stops does not show a stage that went into one).
  int stopStages() const { return stopStages_; }
  // Holds the end stops in a phase in the steps that follow (one per joint; null: all Auto).
  // The array must outlive those steps.
  void holdStops(const StopHold* holds) { holds_ = holds; }
  // First same as last (Dormand-Prince): the last stage is f(t + h, y_n+1), so the next step's
  // first stage reuses it when that step starts where this one ended (same t, q and qdot, bit
  // for bit: not after a rejection, a landing that moved t, the drives' imposed values or
  // held stops) and t is no breakpoint of a load or drive (the stage was taken from the left
  // of a jump there). The results
  // are the same as without; one evaluation a step fewer. On by default for such tables.
  bool reusesLastStage() const { return fsal_; }
  void reuseLastStage(bool on) { fsal_ = on && table_.firstSameAsLast(); }

 private:
  const ButcherTable& table_;
  std::shared_ptr<const Dynamics> owner_;  // keeps dyn_ alive
  const Dynamics& dyn_;                    // *owner_: the step reads it through one load
  std::vector<Eigen::VectorXd> kq_, kv_;   // stage derivatives
  std::vector<double> kw_;
  Eigen::VectorXd q0_, v0_, qi_, vi_;
  double t0_ = 0.0, w0_ = 0.0;
  DynamicsWorkspace ws_;
  long rhsEvals_ = 0;
  int stopStages_ = 0;
  const StopHold* holds_ = nullptr;
  bool fsal_ = false;       // reuse the last stage as the next first one
  bool lastValid_ = false;  // the last stage of the last step is f(lastT_, qi_, vi_)
  double lastT_ = 0.0;
  int lastStops_ = 0;  // end stops acting in that stage
};

}  // namespace efgsim
