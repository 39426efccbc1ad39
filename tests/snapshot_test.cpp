#include <gtest/gtest.h>

#include <cmath>

#include "engine/observables.hpp"
#include "engine/simulator.hpp"
#include "engine/snapshot.hpp"
#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

// The snapshot a renderer draws is the model's state: the sampled centerline ends are the
// beam ends of the history, the sleeve sits on both beams, supports and loads are where the
// scene puts them, with the load's current time factor.
TEST(Snapshot, DescribesTheStateOfTheJointMechanism) {
  const Scene scene = loadScene(test::scenepath("translational_joint.toml"));
  const Model model = buildModel(scene);
  const auto dynamics = std::make_shared<const Dynamics>(Dynamics::build(model));
  const Dynamics& dyn = *dynamics;
  SolverSpec spec = model.solver;
  spec.tEnd = 0.9;
  Simulator sim(dynamics, spec);
  State s = dyn.initialState();
  while (!sim.finished(s)) ASSERT_TRUE(sim.advance(s));
  const Snapshot snap = makeSnapshot(dyn, s, 101);
  const Observables o = observe(dyn, s);
  ASSERT_EQ(snap.beams.size(), 2u);
  for (std::size_t b = 0; b < 2; ++b) {
    ASSERT_EQ(snap.beams[b].centerline.size(), 101u);
    EXPECT_LT((snap.beams[b].centerline.front() - o.beams[b].start.head<2>()).norm(), 1e-12);
    EXPECT_LT((snap.beams[b].centerline.back() - o.beams[b].end.head<2>()).norm(), 1e-12);
    EXPECT_EQ(snap.beams[b].nodes.size(), static_cast<std::size_t>(model.beams[b].nodes()));
  }
  ASSERT_EQ(snap.sleeves.size(), 1u);
  EXPECT_LT((snap.sleeves[0].position - o.beams[0].end.head<2>()).norm(), 1e-12);
  EXPECT_FALSE(snap.sleeves[0].engaged);
  EXPECT_EQ(snap.stops.size(), 2u);
  ASSERT_EQ(snap.supports.size(), 2u);
  EXPECT_LT(snap.supports[0].position.norm(), 1e-12);      // the pin at A stays at A
  EXPECT_NEAR(snap.supports[1].position.y(), 0.0, 1e-12);  // the roller at D stays on y = 0
  EXPECT_TRUE(snap.supports[1].v && !snap.supports[1].u);
  ASSERT_EQ(snap.loads.size(), 1u);
  EXPECT_DOUBLE_EQ(snap.loads[0].moment, model.loads[0].moment);
  const Eigen::Vector2d lo = snap.lower(), hi = snap.upper();
  EXPECT_LE(lo.x(), 0.0);
  EXPECT_GE(hi.x(), 19.0);
}

TEST(Snapshot, AppliesTheLoadHistory) {
  const Scene scene = loadScene(test::scenepath("flying_spaghetti.toml"));
  const Model model = buildModel(scene);
  const Eigen::VectorXd d = Eigen::VectorXd::Zero(model.fullSize);
  EXPECT_DOUBLE_EQ(makeSnapshot(model, d, 1.0).loads[0].force.x(), 8.0);
  EXPECT_DOUBLE_EQ(makeSnapshot(model, d, 3.0).loads[0].force.x(), 0.0);
  const Snapshot s = makeSnapshot(model, d, 0.0, 11);
  EXPECT_LT((s.beams[0].centerline[5] - Eigen::Vector2d(3.0, 4.0)).norm(), 1e-12);
}
