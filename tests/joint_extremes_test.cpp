// The translational joint at the extremes: base steps far above the paper's, a slider that
// starts at a rail end, end-stop stiffness from 1e6 to 1e12.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "engine/step_limit.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

namespace {

struct Built {
  Model model;
  std::shared_ptr<const Dynamics> dyn;
};

std::unique_ptr<Built> build(const std::vector<std::string>& sets) {
  auto b = std::make_unique<Built>();
  b->model = buildModel(loadScene(test::scenepath("translational_joint.toml"), sets));
  b->dyn = std::make_shared<const Dynamics>(Dynamics::build(b->model));
  return b;
}

// Largest |E_total| (the energy balance) and |W_ext| over a run from s to tEnd, every step.
struct Balance {
  double worst = 0.0, work = 0.0;
  void add(const Observables& o) {
    worst = std::max(worst, std::abs(o.total()));
    work = std::max(work, std::abs(o.work));
  }
};

}  // namespace

// A base step whose RK4 stages go into an end stop while its end state is clear of it was
// integrated with the stiff spring at the base step: at dt = 1.78e-3 (impulse split) the
// energy jumped from 1.7 to 3.4e6 in one step at t = 2.059 and the run blew up (also at
// 2.82e-3). Such a step is now redone like one that ends engaged. The runs complete with the
// constraint exact; the balance (measured 6 % and 14 % of the work) is the impulse split's
// second-order contact steps at 1.8 and 2.8 times the paper's step, against 1e4 times the
// work before.
TEST(JointExtremes, AStageIntoAStopIsRedoneWithTheStopResolved) {
  for (double dt : {1.78e-3, 2.82e-3}) {
    const auto b =
        build({"solver.end_stop_integration=impulse", "solver.dt=" + std::to_string(dt)});
    Simulator sim(b->dyn, b->model.solver);
    State s = b->dyn->initialState();
    Balance bal;
    double residual = 0.0;
    while (!sim.finished(s)) {
      ASSERT_TRUE(sim.advance(s)) << "dt = " << dt << ": " << sim.failure().message;
      if (s.step % 10 != 0) continue;
      const Observables o = observe(*b->dyn, s);
      bal.add(o);
      residual = std::max(residual, o.joints[0].residual);
    }
    EXPECT_GE(sim.contacts().size(), 10u) << "dt = " << dt;
    EXPECT_LT(bal.worst, 0.25 * bal.work) << "dt = " << dt;
    EXPECT_LT(residual, 1e-13);
  }
}

// In the joint an unstable step does not blow the displacements up: the mechanism bounds them
// and the growing high mode's energy saturates in place. At dt = the limit estimated at t = 0
// the run used to complete with E_kin + E_strain + E_stop - W_ext = 17710, 25 times the work
// (the highest frequency rises 14 % above its t = 0 value along the run). The energy check
// stops it at t = 0.34, with the limit and a step that works; 0.85 of the limit runs through
// the free motion (to 1.3) with the balance only dissipating.
TEST(JointExtremes, AnInstabilityThatSaturatesIsCaughtByTheEnergyBalance) {
  const auto probe = build({});
  const StepLimit l = stepLimit(*probe->dyn, probe->dyn->initialState().q, probe->model.solver);
  for (double f : {1.0, 0.85}) {
    char dt[64];
    std::snprintf(dt, sizeof dt, "solver.dt=%.17g", f * l.limit());
    const auto b = build({dt, "solver.t_end=1.3"});
    Simulator sim(b->dyn, b->model.solver);
    State s = b->dyn->initialState();
    bool ok = true;
    double worst = -INFINITY;
    while (ok && !sim.finished(s)) {
      ok = sim.advance(s);
      worst = std::max(worst, observe(*b->dyn, s).total());
    }
    if (f == 1.0) {
      ASSERT_FALSE(ok) << "the limit at t = 0 ran through";
      const std::string& m = sim.failure().message;
      EXPECT_NE(m.find("energy was created"), std::string::npos) << m;
      EXPECT_NE(m.find("try solver.dt"), std::string::npos) << m;
      EXPECT_LT(s.t, 0.5);
    } else {
      EXPECT_TRUE(ok) << sim.failure().message;
      EXPECT_LE(worst, 1e-9);
    }
  }
}

// The slider exactly at the rail's end at t = 0 (rail N moved to end at B) starts inside the
// stop's gap g: the spring is compressed by g, E_stop(0) = k g^2 / 2 = 500, and the contact
// begins at t = 0 (it was interpolated to after its own end before). The stop pushes the
// slider onto the rail and the stored energy becomes motion: E_kin + E_strain - W_ext stays
// at 500 within RK4's dissipation of the excited beam modes (measured 0.25 % by t = 0.3).
TEST(JointExtremes, SliderAtTheRailEndAtTimeZeroIsPushedOffTheStop) {
  const auto b = build({"beam.N.start=[-16.0, 0.0]", "beam.N.end=[4.0, 0.0]", "solver.t_end=0.3"});
  const Joint& j = b->model.joints[0];
  EXPECT_DOUBLE_EQ(j.railX0, b->model.beams[1].length);
  Simulator sim(b->dyn, b->model.solver);
  State s = b->dyn->initialState();
  const double e0 = b->dyn->stopEnergy(s.q);
  EXPECT_NEAR(e0, 0.5 * j.stopStiffness * j.stopGap * j.stopGap, 1e-9 * e0);
  double worst = 0.0, residual = 0.0, maxXi = -INFINITY;
  while (!sim.finished(s)) {
    ASSERT_TRUE(sim.advance(s)) << sim.failure().message;
    const Observables o = observe(*b->dyn, s);
    worst = std::max(worst, std::abs(o.total() - e0));
    residual = std::max(residual, o.joints[0].residual);
    maxXi = std::max(maxXi, s.q[j.xi]);
  }
  ASSERT_FALSE(sim.contacts().empty());
  const Contact& c = sim.contacts().front();
  EXPECT_EQ(c.side, +1);
  EXPECT_EQ(c.tStart, 0.0);
  EXPECT_GE(c.tEnd, 0.0);
  EXPECT_LT(c.tEnd, 1e-3) << "released within the first base step";
  EXPECT_EQ(b->dyn->stopEnergy(s.q), 0.0);
  EXPECT_LT(s.q[j.xi], -0.1) << "the slider moved along the rail";
  EXPECT_LT(maxXi, 1e-4) << "it never passed the end by more than the stop's travel";
  EXPECT_LT(worst, 5e-3 * e0);
  EXPECT_LT(residual, 1e-13);
}

// Without an end stop the joint holds only on the rail (beyond its ends the rail is merely
// continued): a slider that starts at the rail's start and is driven off it was integrated
// on, 6 length units past the rail by t = 1. Now the run stops with the joint, the rail, the
// end and the overrun named, at the last state on the rail, and suggests no time step (the
// step is not the cause).
TEST(JointExtremes, SliderLeavingARailWithoutStopIsAFailure) {
  const auto b = build({"beam.N.start=[4.0, 0.0]", "beam.N.end=[24.0, 0.0]",
                        "joint.B.end_stop.enabled=false", "solver.t_end=1"});
  Simulator sim(b->dyn, b->model.solver);
  State s = b->dyn->initialState();
  bool ok = true;
  while (ok && !sim.finished(s)) ok = sim.advance(s);
  ASSERT_FALSE(ok);
  const std::string& m = sim.failure().message;
  EXPECT_NE(m.find("joint 'B': the slider left its rail 'N'"), std::string::npos) << m;
  EXPECT_NE(m.find("past its start"), std::string::npos) << m;
  EXPECT_TRUE(std::isnan(sim.failure().suggestedDt));
  EXPECT_EQ(m.find("try solver.dt"), std::string::npos) << m;
  const double x = b->model.joints[0].railX0 + s.q[b->model.joints[0].xi];
  EXPECT_GE(x, -1e-9 * b->model.beams[1].length) << "the state kept is still on the rail";
  EXPECT_LT(s.t, 0.1);
}

// End-stop stiffness from 1e6 to 1e12 at the paper's base step, through the first contact
// (one run to t = 1.345 shared by all: the stop does not act before). Each is stable, the
// contact starts at the same time, and the slider bounces as a mass m_eff on the spring:
// the contact lasts pi / omega_stop (1.2 ms at 1e6, 1.2 us at 1e12) and is far shorter than
// the beams' motion, so the peak force is v sqrt(k m_eff): F / sqrt(k) is the same for every
// k that stops the slider fast (measured 2.618 at 1e6 and 2.644 from 1e8 on with sub-steps;
// 2.611 and 2.677 with the impulse split, whose contact steps are second order). Sub-steps
// cost sqrt(k): 1e12 needs 1e5 RK4 sub-steps for this contact (docs/stability.md), so they
// run to 1e10 here, the impulse split (the stop's exact flow at any k) to 1e12.
TEST(JointExtremes, EndStopStiffnessFrom1e6To1e12) {
  const auto base = build({});
  SolverSpec pre = base->model.solver;
  pre.tEnd = 1.345;
  Simulator warm(base->dyn, pre);
  State s0 = base->dyn->initialState();
  while (!warm.finished(s0)) ASSERT_TRUE(warm.advance(s0)) << warm.failure().message;
  ASSERT_TRUE(warm.contacts().empty());
  for (const char* mode : {"substeps", "impulse"}) {
    std::vector<double> ratio;
    for (double k : {1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12}) {
      if (std::string(mode) == "substeps" && k > 1e10) continue;
      char ks[64];
      std::snprintf(ks, sizeof ks, "joint.B.end_stop.stiffness=%g", k);
      const auto b = build({ks, std::string("solver.end_stop_integration=") + mode});
      SolverSpec spec = b->model.solver;
      spec.tEnd = 1.352;
      Simulator sim(b->dyn, spec);
      State s = s0;
      const double e0 = observe(*b->dyn, s).total();
      double worst = 0.0;
      while (!sim.finished(s)) {
        ASSERT_TRUE(sim.advance(s)) << mode << " k = " << k << ": " << sim.failure().message;
        worst = std::max(worst, std::abs(observe(*b->dyn, s).total() - e0));
      }
      ASSERT_EQ(sim.contacts().size(), 1u) << mode << " k = " << k;
      const Contact& c = sim.contacts().front();
      EXPECT_NEAR(c.tStart, 1.349915, 5e-6) << mode << " k = " << k;
      EXPECT_GT(c.tEnd, c.tStart);
      ratio.push_back(c.peakForce / std::sqrt(k));
      // the slider rebounds: it leaves the stop, moving away from the rail's start
      EXPECT_GT(s.qdot[b->model.joints[0].xi], 0.0) << mode << " k = " << k;
      // the balance over the contact: measured 3e-5 of the work with sub-steps, 3e-3 with the split
      const double tol = std::string(mode) == "substeps" ? 1e-4 : 5e-3;
      EXPECT_LT(worst, tol * std::abs(s.work)) << mode << " k = " << k;
    }
    // within 3 % of the stiffest for all, 0.2 % from 1e8 on (the softest stops' contacts
    // last as long as a base step and feel the beams)
    for (std::size_t i = 0; i < ratio.size(); ++i)
      EXPECT_NEAR(ratio[i], ratio.back(), (i < 2 ? 0.03 : 0.002) * ratio.back())
          << mode << " " << i;
  }
}
