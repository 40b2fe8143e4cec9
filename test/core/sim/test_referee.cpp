// FlightGoggles reporter rules: gate events, order, skipped gates, outcomes, score, results.yaml.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include "sim/referee.h"
#include "sim_test_util.h"

using namespace dr;
using namespace dr_test;

namespace {
// Three 2 x 2 m gates in the planes y = 0, 10, 20, centred at x = 0, z = 2.
std::vector<Gate> threeGates() {
  std::vector<Gate> gates;
  for (int i = 0; i < 3; ++i) {
    Gate g;
    g.name = "G" + std::to_string(i);
    const double y = 10.0 * i;
    g.corners = {Eigen::Vector3d(-1, y, 1), Eigen::Vector3d(1, y, 1), Eigen::Vector3d(1, y, 3), Eigen::Vector3d(-1, y, 3)};
    gates.push_back(g);
  }
  return gates;
}
const Eigen::Vector3d kV(0, 5, 0);
}  // namespace

TEST(Referee, GateEventBoxAndPlaneDistance) {
  const Gate g = threeGates()[0];
  EXPECT_TRUE(Referee::isEvent(g, {0, 0, 2}, 0.1, 0.3));
  // For a gate in an axis plane the inflated box is only 0.2 m thick: it, not gate_width, limits.
  EXPECT_TRUE(Referee::isEvent(g, {0, 0.09, 2}, 0.1, 0.3));
  EXPECT_TRUE(Referee::isEvent(g, {0, -0.09, 2}, 0.1, 0.3));  // no direction check
  EXPECT_FALSE(Referee::isEvent(g, {0, 0.11, 2}, 0.1, 0.3));
  EXPECT_TRUE(Referee::isEvent(g, {1.09, 0, 2}, 0.1, 0.3));   // inflated box
  EXPECT_FALSE(Referee::isEvent(g, {1.11, 0, 2}, 0.1, 0.3));  // beside the gate
  EXPECT_TRUE(Referee::isEvent(g, {0, 0, 3.09}, 0.1, 0.3));
  EXPECT_FALSE(Referee::isEvent(g, {0, 0, 0.89}, 0.1, 0.3));
  // A diagonal gate (plane x = y): its box is wide in x and y, so gate_width (0.3 m) decides.
  Gate d;
  d.corners = {Eigen::Vector3d(-1, -1, 1), Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, 1, 3), Eigen::Vector3d(-1, -1, 3)};
  EXPECT_TRUE(Referee::isEvent(d, {0.2, -0.2, 2}, 0.1, 0.3));     // 0.283 m from the plane
  EXPECT_TRUE(Referee::isEvent(d, {-0.2, 0.2, 2}, 0.1, 0.3));
  EXPECT_FALSE(Referee::isEvent(d, {0.22, -0.22, 2}, 0.1, 0.3));  // 0.311 m
}

TEST(Referee, PassCountsBesideDoesNotAndTimesStartAtArming) {
  Referee r(threeGates(), 0.3, 300.0);
  r.update(1.0, {0, 0, 2}, kV);  // before arming: ignored
  EXPECT_EQ(r.gatesPassed(), 0);
  r.start(2.0);
  r.update(3.0, {3, 0, 2}, kV);  // beside gate 0
  EXPECT_EQ(r.gatesPassed(), 0);
  EXPECT_EQ(r.update(3.5, {0, 0.05, 2}, kV), 1);
  EXPECT_TRUE(r.gates()[0].passed);
  EXPECT_DOUBLE_EQ(r.gates()[0].time, 1.5);
  EXPECT_EQ(r.update(3.6, {0, 0.05, 2}, kV), 0);  // a gate counts once
  EXPECT_EQ(r.nextGate(), 1);
  r.update(5.0, {0, 10, 2}, kV);
  r.update(7.0, {0, 20, 2}, Eigen::Vector3d(0, 10, 0));
  EXPECT_EQ(r.outcome(), Referee::Outcome::Completed);
  EXPECT_EQ(r.gatesPassed(), 3);
  EXPECT_DOUBLE_EQ(r.lapTime(), 5.0);
  EXPECT_DOUBLE_EQ(r.score(), 30.0 - 5.0);
  EXPECT_DOUBLE_EQ(r.maxSpeed(), 10.0);
  EXPECT_NEAR(r.meanSpeed(), (5 * 3.0 + 10 * 2.0) / 5.0, 1e-12);  // |v| held since the previous update
  r.update(8.0, {0, 0, 2}, kV);  // finished: ignored
  EXPECT_DOUBLE_EQ(r.raceTime(), 5.0);
}

TEST(Referee, OutOfOrderFailsTheSkippedGates) {
  Referee r(threeGates(), 0.3, 300.0);
  r.start(0.0);
  r.update(1.0, {0, 10, 2}, kV);  // gate 1 first
  EXPECT_TRUE(r.gates()[0].failed);
  EXPECT_FALSE(r.gates()[0].passed);
  EXPECT_TRUE(r.gates()[1].passed);
  r.update(2.0, {0, 0, 2}, kV);  // going back to gate 0 does not count any more
  EXPECT_FALSE(r.gates()[0].passed);
  r.update(3.0, {0, 20, 2}, kV);
  EXPECT_EQ(r.outcome(), Referee::Outcome::Completed);  // FlightGoggles: the last gate ends the challenge
  EXPECT_EQ(r.gatesPassed(), 2);
  EXPECT_DOUBLE_EQ(r.score(), 20.0 - 3.0);
  // Jumping straight to the last gate fails all the others.
  Referee s(threeGates(), 0.3, 300.0);
  s.start(0.0);
  s.update(1.0, {0, 20, 2}, kV);
  EXPECT_TRUE(s.gates()[0].failed && s.gates()[1].failed);
  EXPECT_EQ(s.gatesPassed(), 1);
}

TEST(Referee, TimeoutCollisionInterruptScoreZero) {
  Referee t(threeGates(), 0.3, 300.0);
  t.start(1.0);
  t.update(2.0, {0, 0, 2}, kV);
  t.update(300.9, {5, 5, 5}, kV);
  EXPECT_EQ(t.outcome(), Referee::Outcome::Running);
  t.update(301.0, {5, 5, 5}, kV);
  EXPECT_EQ(t.outcome(), Referee::Outcome::Timeout);
  EXPECT_DOUBLE_EQ(t.score(), 0.0);
  EXPECT_TRUE(std::isnan(t.lapTime()));

  Referee c(threeGates(), 0.3, 300.0);
  c.start(0.0);
  c.update(1.0, {0, 0, 2}, kV);
  c.collision(1.5, "G1");
  EXPECT_EQ(c.outcome(), Referee::Outcome::Collision);
  EXPECT_EQ(c.collisionWith(), "G1");
  c.update(2.0, {0, 10, 2}, kV);  // the run has ended
  EXPECT_EQ(c.gatesPassed(), 1);
  EXPECT_DOUBLE_EQ(c.score(), 0.0);
  c.interrupt(3.0);
  EXPECT_EQ(c.outcome(), Referee::Outcome::Collision);

  Referee i(threeGates(), 0.3, 300.0);
  i.start(0.0);
  i.interrupt(4.0);
  EXPECT_EQ(i.outcome(), Referee::Outcome::Interrupted);
}

TEST(Referee, ResultsYamlInFlightGogglesStyle) {
  Referee r(threeGates(), 0.3, 300.0);
  r.start(0.0);
  r.update(1.0, {0, 10, 2}, kV);
  r.update(2.5, {0, 20, 2}, kV);
  const std::string path = "/tmp/dr_sim_test_results.yaml";
  r.writeResultsYaml(path);
  const YAML::Node y = YAML::LoadFile(path);
  EXPECT_EQ(y["Gate0"]["Name"].as<std::string>(), "G0");
  EXPECT_EQ(y["Gate0"]["Success"].as<std::string>(), "False");
  EXPECT_EQ(y["Gate1"]["Success"].as<std::string>(), "True");
  EXPECT_DOUBLE_EQ(y["Gate1"]["Time"].as<double>(), 1.0);
  EXPECT_EQ(y["Gate1"]["Location"].size(), 3u);
  EXPECT_EQ(y["Result"].as<std::string>(), "Challenge Completed");
  EXPECT_EQ(y["outcome"].as<std::string>(), "completed");
  EXPECT_DOUBLE_EQ(y["lap_time"].as<double>(), 2.5);
  EXPECT_DOUBLE_EQ(y["score"].as<double>(), 20.0 - 2.5);
  EXPECT_EQ(y["gates_passed"].as<int>(), 2);
  EXPECT_DOUBLE_EQ(y["max_speed"].as<double>(), 5.0);
  EXPECT_DOUBLE_EQ(y["mean_speed"].as<double>(), 5.0);
  EXPECT_THROW(r.writeResultsYaml("/nonexistent/dir/results.yaml"), std::runtime_error);
  // The course constructor takes the true race gates in order.
  const Course c = nominalCourse();
  Referee rc(c);
  ASSERT_EQ(rc.gates().size(), 11u);
  EXPECT_EQ(rc.gates()[0].name, "Gate10");
}

TEST(Referee, UnreachedGatesAreLeftOutOfTheResults) {
  // FlightGoggles' reporter writes a gate once it is passed or skipped, never one not reached yet.
  Referee r(threeGates(), 0.3, 300.0);
  r.start(0.0);
  r.update(1.0, {0, 10, 2}, kV);  // passes G1, skipping G0; G2 is never reached
  r.collision(1.5, "ground");
  const YAML::Node y = YAML::Load(r.resultsYaml());
  EXPECT_EQ(y["Gate0"]["Success"].as<std::string>(), "False");
  EXPECT_EQ(y["Gate1"]["Success"].as<std::string>(), "True");
  EXPECT_FALSE(y["Gate2"]);
  EXPECT_EQ(y["Result"].as<std::string>(), "Collision");
  Referee none(threeGates(), 0.3, 300.0);
  none.start(0.0);
  none.interrupt(2.0);
  const YAML::Node n = YAML::Load(none.resultsYaml());
  EXPECT_FALSE(n["Gate0"]);
  EXPECT_EQ(n["Result"].as<std::string>(), "Interrupted");
}
