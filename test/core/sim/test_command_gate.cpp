// The bridge's command acceptance: only the current period's command, clamped to the vehicle.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/command_gate.h"

using namespace dr;

namespace {
CommandGateParams params() {
  CommandGateParams p;
  p.max_thrust = 36.98;
  p.max_rate = 30.0;
  p.tol = 0.25 / 960;
  return p;
}
RateThrustCommand cmd(double t, double thrust = 9.81, Eigen::Vector3d rates = Eigen::Vector3d::Zero()) {
  RateThrustCommand c;
  c.t = t;
  c.thrust = thrust;
  c.rates = rates;
  return c;
}
}  // namespace

TEST(CommandGate, LockstepTakesOnlyThisPeriodsCommandAndAForgedStampChangesNothing) {
  CommandGate g(params());
  const double dt = 4.0 / 960;
  RateThrustCommand c = cmd(0.0);
  EXPECT_EQ(g.check(&c, 0.0, true), CommandGate::Verdict::Accepted);
  c = cmd(1e6);  // forged: used to switch lockstep off for the rest of the race
  EXPECT_EQ(g.check(&c, dt, true), CommandGate::Verdict::Future);
  c = cmd(dt);  // the real command of the next period is still taken
  EXPECT_EQ(g.check(&c, dt, true), CommandGate::Verdict::Accepted);
  EXPECT_DOUBLE_EQ(g.lastAccepted(), dt);
  c = cmd(0.0);  // a late command of an earlier period
  EXPECT_EQ(g.check(&c, 2 * dt, true), CommandGate::Verdict::Past);
  c = cmd(3 * dt);  // one period early
  EXPECT_EQ(g.check(&c, 2 * dt, true), CommandGate::Verdict::Future);
  EXPECT_EQ(g.count(CommandGate::Verdict::Future), 2u);
  EXPECT_EQ(g.count(CommandGate::Verdict::Past), 1u);
  EXPECT_EQ(g.count(CommandGate::Verdict::Accepted), 2u);
}

TEST(CommandGate, RealtimeTakesRecentMonotonicCommands) {
  CommandGate g(params());
  RateThrustCommand c = cmd(0.95);
  EXPECT_EQ(g.check(&c, 1.0, false), CommandGate::Verdict::Accepted);  // 50 ms of pipeline latency
  c = cmd(0.5);
  EXPECT_EQ(g.check(&c, 1.0, false), CommandGate::Verdict::Past);  // older than the window
  c = cmd(0.94);
  EXPECT_EQ(g.check(&c, 1.0, false), CommandGate::Verdict::Past);  // older than the last one taken
  c = cmd(1.5);
  EXPECT_EQ(g.check(&c, 1.0, false), CommandGate::Verdict::Future);
}

TEST(CommandGate, ClampsThrustAndRatesToTheVehicleAndRefusesNonFinite) {
  CommandGate g(params());
  RateThrustCommand c = cmd(0.0, 1e9, Eigen::Vector3d(1e6, -1e6, 5.0));
  EXPECT_EQ(g.check(&c, 0.0, true), CommandGate::Verdict::Clamped);
  EXPECT_DOUBLE_EQ(c.thrust, 36.98);
  EXPECT_DOUBLE_EQ(c.rates.x(), 30.0);
  EXPECT_DOUBLE_EQ(c.rates.y(), -30.0);
  EXPECT_DOUBLE_EQ(c.rates.z(), 5.0);
  for (RateThrustCommand bad : {cmd(0.0, NAN), cmd(0.0, -1.0), cmd(NAN), cmd(0.0, 9.81, Eigen::Vector3d(INFINITY, 0, 0))})
    EXPECT_EQ(g.check(&bad, 0.0, true), CommandGate::Verdict::NotFinite);
  EXPECT_EQ(g.count(CommandGate::Verdict::NotFinite), 4u);
  EXPECT_EQ(g.count(CommandGate::Verdict::Clamped), 1u);
}
