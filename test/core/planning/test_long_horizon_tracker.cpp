// LongHorizonTracker: the gate bookkeeping the long-horizon node and the batch racer share.
#include <gtest/gtest.h>

#include <cmath>

#include "planning/long_horizon.h"

using namespace dr;

namespace {
PlannerParams params() { return PlannerParams::load(std::string(DR_SOURCE_DIR) + "/config/profiles/thesis_normal.yaml"); }

// A 2 m x 2 m gate in a plane x = const, centred at (x, y, 3).
LongHorizonTracker::Corners gateAt(double x, double y) {
  return {Eigen::Vector3d(x, y - 1, 4), Eigen::Vector3d(x, y + 1, 4), Eigen::Vector3d(x, y + 1, 2),
          Eigen::Vector3d(x, y - 1, 2)};
}

VehicleState at(double t, const Eigen::Vector3d& p) {
  VehicleState s;
  s.t = t;
  s.p = p;
  return s;
}
}  // namespace

TEST(LongHorizonTracker, PlansThroughRemainingGatesAndAdvancesOnCrossing) {
  LongHorizonTracker tr(params(), {"A", "B"}, {gateAt(10, 0), gateAt(20, 0)});
  EXPECT_FALSE(tr.plan());  // no state yet
  tr.updateState(at(0, {0, 0, 3}));
  EXPECT_GT(tr.gates()[0].normal.x(), 0.99);  // oriented along the race (+x), whatever the corner order
  ASSERT_TRUE(tr.plan());
  const Trajectory& t1 = tr.trajectory();
  const double d = params().gates.approach_distance;  // the plan ends at B's exit point
  EXPECT_NEAR((t1.position(t1.endTime()) - Eigen::Vector3d(20 + d, 0, 3)).norm(), 0.0, 1e-6);
  EXPECT_EQ(tr.nextGate(), 0);
  EXPECT_FALSE(tr.updateState(at(1, {9.9, 0.2, 3})));
  EXPECT_TRUE(tr.updateState(at(1.1, {10.1, 0.2, 3})));  // crossed gate A inside its opening
  EXPECT_EQ(tr.nextGate(), 1);
  tr.updateState(at(2, {19.9, 0, 3}));
  EXPECT_TRUE(tr.updateState(at(2.1, {20.1, 0, 3})));
  EXPECT_TRUE(tr.finished());
  EXPECT_FALSE(tr.plan());  // nothing left to plan; the last trajectory is kept
  EXPECT_FALSE(tr.trajectory().empty());
}

TEST(LongHorizonTracker, GateEstimatesMoveThePlanAndBadOnesAreIgnored) {
  LongHorizonTracker tr(params(), {"A"}, {gateAt(10, 0)});
  tr.updateState(at(0, {0, 0, 3}));
  ASSERT_TRUE(tr.setGateCorners(0, gateAt(10, 1.5), 0.0));  // the gate is 1.5 m further left
  ASSERT_TRUE(tr.plan());
  const Trajectory& t = tr.trajectory();
  EXPECT_NEAR(t.position(t.endTime()).y(), 1.5, 1e-6);
  EXPECT_GT(tr.gates()[0].normal.x(), 0.99);  // still along the flight direction
  LongHorizonTracker::Corners bad = gateAt(10, 0);
  bad[2].x() = std::nan("");
  EXPECT_FALSE(tr.setGateCorners(0, bad, 0.0));
  EXPECT_FALSE(tr.setGateCorners(3, gateAt(10, 0), 0.0));  // no such gate
  EXPECT_NEAR(tr.gates()[0].center.y(), 1.5, 1e-9);
  EXPECT_THROW(LongHorizonTracker(params(), {"A", "B"}, {gateAt(10, 0)}), std::invalid_argument);
}

// The drag estimated in flight (LongHorizon::setDragCoefficient): a value that is not a drag is refused and the
// plans keep theirs; a real one is taken and the next plan is allocated for it (more drag, a slower plan).
TEST(LongHorizonTracker, ADragEstimateIsTakenAndABadOneRefused) {
  // The default profile: its limits count the drag (thesis_normal's do not).
  const PlannerParams p = PlannerParams::load(std::string(DR_SOURCE_DIR) + "/config/profiles/generalist.yaml");
  LongHorizonTracker tr(p, {"A", "B"}, {gateAt(10, 0), gateAt(30, 5)});
  tr.updateState(at(0, {0, 0, 3}));
  ASSERT_TRUE(tr.plan());
  const double before = tr.trajectory().duration();
  EXPECT_FALSE(tr.setDragCoefficient(std::nan("")));
  EXPECT_FALSE(tr.setDragCoefficient(-0.1));
  EXPECT_FALSE(tr.setDragCoefficient(INFINITY));
  ASSERT_TRUE(tr.plan());
  EXPECT_NEAR(tr.trajectory().duration(), before, 1e-9);
  ASSERT_TRUE(tr.setDragCoefficient(0.5));
  ASSERT_TRUE(tr.plan());
  EXPECT_GT(tr.trajectory().duration(), before + 0.05);
}

// After the last gate (long_horizon.stop_accel): one plan more, a braking piece along the velocity to a hover
// point held at rest, not below gates.crossing_min_height, clear of every gate's frame by stop_clearance. Braking
// straight at stop_accel would stop in the frame of gate A (flown first, the other way, its bar across the path
// 7.4 m past the finish); the stop brakes twice as hard and hovers before it.
TEST(LongHorizonTracker, StopsClearOfTheGatesAfterTheLastOne) {
  PlannerParams p = params();
  p.long_horizon.stop_accel = 10.0;
  p.long_horizon.stop_clearance = 1.0;
  p.gates.crossing_min_height = 3.5;
  LongHorizonTracker tr(p, {"A", "C", "B"}, {gateAt(7.5, 1.2), gateAt(-20, 0), gateAt(0, 0)});
  tr.updateState(at(0, {15, 1.2, 3}));  // A and C are flown towards -x, then B towards +x
  tr.updateState(at(0.5, {7.6, 1.2, 3}));
  EXPECT_TRUE(tr.updateState(at(0.6, {7.4, 1.2, 3})));
  tr.updateState(at(1.5, {-19.9, 0, 3}));
  EXPECT_TRUE(tr.updateState(at(1.6, {-20.1, 0, 3})));
  tr.updateState(at(2.0, {-0.1, 0, 3}));
  VehicleState s = at(2.1, {0.1, 0, 3});
  s.v = Eigen::Vector3d(15, 0, 0);
  EXPECT_TRUE(tr.updateState(s));
  ASSERT_TRUE(tr.finished());
  ASSERT_TRUE(tr.plan());
  const Trajectory& stop = tr.trajectory();
  const Eigen::Vector3d hover = stop.position(stop.t0() + 100.0);
  EXPECT_LT(stop.derivative(stop.t0() + 100.0, 1).norm(), 1e-9);
  EXPECT_NEAR(hover.z(), 3.5, 1e-9);                             // raised to the floor
  EXPECT_LT(hover.x(), 7.5 - 1.0);                               // before A's plane by the clearance
  EXPECT_NEAR(hover.x(), 0.1 + 15.0 * 15.0 / (2 * 20.0), 1e-6);  // 2 x stop_accel along x
  EXPECT_NEAR((stop.derivative(stop.t0(), 1) - s.v).norm(), 0.0, 1e-9);
  EXPECT_TRUE(isValid(stop.reference(stop.t0() + 3600.0)));
  EXPECT_FALSE(tr.plan());  // the stop is planned once
  // Without a gate in the way: at stop_accel.
  LongHorizonTracker free_tr(p, {"B"}, {gateAt(0, 0)});
  free_tr.updateState(at(2.0, {-0.1, 0, 3}));
  EXPECT_TRUE(free_tr.updateState(s));
  ASSERT_TRUE(free_tr.plan());
  EXPECT_NEAR(free_tr.trajectory().position(s.t + 100).x(), 0.1 + 15.0 * 15.0 / (2 * 10.0), 1e-6);
}
