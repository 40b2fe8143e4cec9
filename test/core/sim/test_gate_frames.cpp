// Gate frame geometry: sphere collisions with bars and ground, segment occlusion, ray casts.
#include <gtest/gtest.h>

#include "sim/gate_frames.h"
#include "sim_test_util.h"

using namespace dr;
using namespace dr_test;

TEST(GateFrames, EveryGateHasFourBarsAroundItsMarkers) {
  const Course c = nominalCourse();
  const GateFrames f(c.trueGates(), GateFrameParams());
  EXPECT_EQ(f.boxes().size(), 4 * c.trueGates().size());
  for (size_t gi = 0; gi < c.trueGates().size(); ++gi) {
    const Gate& g = c.trueGates()[gi];
    // The opening is clear: the centre of every gate is free for the 0.15 m sphere.
    EXPECT_EQ(f.sphereContact(g.center(), 0.15), GateFrames::kNone) << g.name;
    // Each marker lies on the surface of its frame (distance 0 to the nearest bar).
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(f.sphereContact(g.corners[k], 0.01), static_cast<int>(gi)) << g.name << " corner " << k;
      EXPECT_EQ(f.sphereContact(g.corners[k] + 0.05 * (g.center() - g.corners[k]).normalized(), 0.01),
                GateFrames::kNone)
          << g.name << " corner " << k;
    }
  }
}

TEST(GateFrames, SphereTouchesBarsAndGround) {
  const Course c = twoGateCourse();
  GateFrameParams p;
  const GateFrames f(c.trueGates(), p);
  const double r = 0.15;
  // GateA: plane x = 10, opening |y| < 1, 1 < z < 3; bars 0.2 m wide outside, 0.2 m deep.
  EXPECT_EQ(f.sphereContact({10, 0, 2}, r), GateFrames::kNone);
  EXPECT_EQ(f.sphereContact({10, 0.84, 2}, r), GateFrames::kNone);  // 0.16 m from the right bar
  EXPECT_EQ(f.sphereContact({10, 0.86, 2}, r), 0);                 // 0.14 m: touching
  EXPECT_EQ(f.sphereContact({10, 1.1, 2}, r), 0);                  // inside the bar
  EXPECT_EQ(f.sphereContact({10 - 0.1 - 0.16, 1.1, 2}, r), GateFrames::kNone);  // in front of the bar face
  EXPECT_EQ(f.sphereContact({10 - 0.1 - 0.14, 1.1, 2}, r), 0);
  EXPECT_EQ(f.sphereContact({10, 1.2 + 0.14, 2}, r), 0);   // outer side of the bar
  EXPECT_EQ(f.sphereContact({10, 1.2 + 0.16, 2}, r), GateFrames::kNone);
  EXPECT_EQ(f.sphereContact({10, 1.1, 3.3}, r), 0);        // the corner overlap is solid
  EXPECT_EQ(f.sphereContact({20, 0, 0.86}, r), 1);         // GateB's bottom bar
  EXPECT_EQ(f.sphereContact({5, 0, 0.14}, r), GateFrames::kGround);
  EXPECT_EQ(f.sphereContact({5, 0, 0.16}, r), GateFrames::kNone);
  EXPECT_EQ(f.sphereContact({5, 0, -1.0}, r), GateFrames::kGround);
}

TEST(GateFrames, SegmentsAndRays) {
  const Course c = twoGateCourse();
  const GateFrames f(c.trueGates(), GateFrameParams());
  EXPECT_FALSE(f.segmentBlocked({0, 0, 2}, {30, 0, 2}));      // through both openings
  EXPECT_TRUE(f.segmentBlocked({0, 1.1, 2}, {30, 1.1, 2}));   // along the bars
  EXPECT_FALSE(f.segmentBlocked({0, 1.1, 2}, {9.8, 1.1, 2}));  // stops short of the bar
  EXPECT_TRUE(f.segmentBlocked({0, 0, 2}, {5, 0, -1}));       // into the ground
  EXPECT_FALSE(f.segmentBlocked({0, 0, 2}, {0, 0, 2}));
  // A marker seen from the front is not hidden by its own frame; from far outside the frame it is.
  EXPECT_FALSE(f.markerOccluded({0, 0, 2}, {10, 1, 3}));
  EXPECT_TRUE(f.markerOccluded({10, 5, 2}, {10, 1, 3}));  // looking along the gate plane through the bar
  // Ray casts: straight down to the ground, down onto a bar top, sideways, and nothing.
  EXPECT_NEAR(f.raycast({5, 0, 4}, {0, 0, -1}, 20), 4.0, 1e-12);
  EXPECT_NEAR(f.raycast({10, 0, 6}, {0, 0, -1}, 20), 6 - 3.2, 1e-12);  // top bar of GateA
  EXPECT_NEAR(f.raycast({10, 0, 6}, {0, 0, -1}, 20, false), 6.0, 1e-12);
  EXPECT_EQ(f.raycast({0, 0, 2}, {1, 0, 0}, 40), std::numeric_limits<double>::infinity());
  EXPECT_NEAR(f.raycast({0, 1.1, 2}, {1, 0, 0}, 40), 9.9, 1e-12);
  EXPECT_EQ(f.raycast({5, 0, 30}, {0, 0, -1}, 20), std::numeric_limits<double>::infinity());  // beyond max
  const Eigen::Vector3d d45 = Eigen::Vector3d(1, 0, -1).normalized();
  EXPECT_NEAR(f.raycast({0, 0, 2}, d45, 20), 2 * std::sqrt(2.0), 1e-12);
}

TEST(GateFrames, ParamsFromYaml) {
  GateFrameParams p = GateFrameParams::fromYaml(YamlFile::fromString("gate_frame: {bar_width: 0.3}\n", "g.yaml"));
  EXPECT_DOUBLE_EQ(p.bar_width, 0.3);
  EXPECT_DOUBLE_EQ(p.bar_depth, GateFrameParams().bar_depth);
  const std::string e = errorOf([] { GateFrameParams::fromYaml(YamlFile::fromString("gate_frame: {bar_depth: -1}\n", "g.yaml")); });
  EXPECT_TRUE(contains(e, "g.yaml") && contains(e, "gate_frame.bar_depth")) << e;
}
