#include <gtest/gtest.h>

#include "tests/test_support.hpp"
#include "tools/scene/scene_loader.hpp"

using namespace efgsim;

// The unknowns of a model add up by beam and joint: every parameter of a beam is free, fixed
// by a support or dependent (a slider point), the generalized coordinates are the free ones
// plus one xi per joint and nothing else, and only a joint with an end stop makes stops
// evaluated. (efgsim check prints these counts; Cli.CheckReportsWhatEachSceneModels.)
TEST(ModelContents, UnknownsAddUpByBeamAndJoint) {
  struct Case {
    const char* scene;
    std::vector<std::string> sets;
    int xis;
    bool stops;
  };
  for (const Case& c :
       {Case{"cantilever.toml", {}, 0, false}, Case{"flying_spaghetti.toml", {}, 0, false},
        Case{"translational_joint.toml", {}, 1, true},
        Case{"translational_joint.toml", {"joint.B.end_stop.enabled=false"}, 1, false}}) {
    const Model m = buildModel(loadScene(test::scenepath(c.scene), c.sets));
    int free = 0, dependent = 0;
    for (int b = 0; b < static_cast<int>(m.beams.size()); ++b) {
      const Model::BeamDofs d = m.dofs(b);
      EXPECT_EQ(d.free + d.fixed + d.dependent, m.beams[b].params()) << c.scene;
      free += d.free;
      dependent += d.dependent;
    }
    EXPECT_EQ(static_cast<int>(m.joints.size()), c.xis) << c.scene;
    EXPECT_EQ(m.freeSize, free + c.xis) << c.scene << ": no coordinate beyond the free ones and xi";
    EXPECT_EQ(dependent, 2 * c.xis) << c.scene << ": u, v of each slider point";
    EXPECT_EQ(m.anyStop(), c.stops) << c.scene;
  }
}

// A joint's sliding coordinate is an unknown of the equations of motion only: a static scene
// with a joint is bad input located at the joint (it used to pass check and fail in the solver
// with exit status 3).
TEST(ModelContents, AJointNeedsADynamicScene) {
  try {
    buildModel(loadScene(test::scenepath("translational_joint.toml"), {"solver.kind=static"}));
    ADD_FAILURE() << "a static scene with a joint was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key, "joint.B");
    EXPECT_NE(e.message.find("solver.kind = \"dynamic\""), std::string::npos) << e.what();
  }
}
