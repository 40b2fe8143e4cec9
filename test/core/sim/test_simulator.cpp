// The composed simulator: sensor rates, IMU and rangefinder statistics, arming, gate passes,
// collisions with frames and ground, determinism.
#include <gtest/gtest.h>

#include <limits>
#include <map>

#include <cmath>

#include "sim/race_session.h"
#include "sim/simulator.h"
#include "sim_test_util.h"

using namespace dr;
using namespace dr_test;

namespace {

SimParams loadSim(bool noise = false) {
  SimParams p = SimParams::fromYaml(YamlFile::load(DR_SOURCE_DIR "/config/vehicle/flightgoggles.yaml"));
  p.vehicle.process_noise = noise;
  return p;
}

RateThrustCommand cmd(double thrust, const Eigen::Vector3d& rates = Eigen::Vector3d::Zero()) {
  RateThrustCommand c;
  c.thrust = thrust;
  c.rates = rates;
  return c;
}

// Steps until the reset timeout has passed (arming is strictly after it), then arms (9.9 N) and
// switches to hover thrust.
void arm(Simulator& sim) {
  while (sim.time() <= sim.params().vehicle.reset_timeout + 1e-9) sim.step();
  sim.setCommand(cmd(sim.params().vehicle.min_arming_thrust));
  ASSERT_TRUE(sim.quadrotor().armed());
  sim.setCommand(cmd(sim.params().vehicle.hoverThrust()));
}

// A small test pilot (truth feedback): holds altitude z0 and lateral y0, zero yaw, and pitches
// to fly along +x at speed v.
RateThrustCommand pilot(const VehicleState& s, double z0, double y0, double v) {
  const double g = 9.81;
  const double ax = std::clamp(1.5 * (v - s.v.x()), -3.0, 3.0);
  const double ay = 2.0 * (y0 - s.p.y()) - 2.5 * s.v.y();
  const double az = 4.0 * (z0 - s.p.z()) - 3.0 * s.v.z();
  const double pitch = std::atan2(ax, g + az), roll = -std::atan2(ay, g + az);
  const Eigen::Quaterniond qd(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  const Eigen::AngleAxisd err(s.q.conjugate() * qd);
  Eigen::Vector3d e = err.angle() * err.axis();
  if (err.angle() > M_PI) e = (err.angle() - 2 * M_PI) * err.axis();
  const double tilt = std::acos(std::clamp((s.q * Eigen::Vector3d::UnitZ()).z(), 0.3, 1.0));
  return cmd((g + az) / std::cos(tilt), 8.0 * e);
}

}  // namespace

// The race's rules refuse a bad value naming the key (the bridge's ~control_period_steps, ~max_sim_time, ~linger and
// the batch racer's flags end here).
TEST(RaceSession, RefusesBadRulesNamingTheKey) {
  EXPECT_NO_THROW(RaceSession::Params{}.check());
  for (const auto& [p, key] : std::vector<std::pair<RaceSession::Params, std::string>>{
           {{0, 0.0, 0.0, true}, "control_period_steps"},
           {{97, 0.0, 0.0, true}, "control_period_steps"},
           {{4, -1.0, 0.0, true}, "max_sim_time"},
           {{4, NAN, 0.0, true}, "max_sim_time"},
           {{4, 0.0, 20.0, true}, "linger"},
           {{4, 0.0, NAN, true}, "linger"}}) {
    try {
      p.check();
      ADD_FAILURE() << "accepted a bad " << key;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

TEST(Simulator, ParamsFromTheVehicleFile) {
  const SimParams p = loadSim();
  EXPECT_DOUBLE_EQ(p.range_variance, 0.009);
  EXPECT_DOUBLE_EQ(p.range_max, 20.0);
  EXPECT_DOUBLE_EQ(p.imu_rate, 960.0);
  YAML::Node n = YAML::Clone(YamlFile::load(DR_SOURCE_DIR "/config/vehicle/flightgoggles.yaml").node());
  n["camera"]["rate"] = 50.0;  // 960 / 50 is not an integer
  const std::string e = errorOf([&] { SimParams::fromYaml(YamlFile(n, "veh.yaml", "")); });
  EXPECT_TRUE(contains(e, "veh.yaml") && contains(e, "camera.rate")) << e;
  n = YAML::Clone(YamlFile::load(DR_SOURCE_DIR "/config/vehicle/flightgoggles.yaml").node());
  n["camera"]["latency"] = 0.02;  // 19.2 steps: not silently rounded
  const std::string l = errorOf([&] { SimParams::fromYaml(YamlFile(n, "veh.yaml", "")); });
  EXPECT_TRUE(contains(l, "veh.yaml") && contains(l, "camera.latency") && contains(l, "0.02")) << l;
}

TEST(Simulator, SensorRatesAndArming) {
  const Course c = nominalCourse();
  Simulator sim(loadSim(), c, 1);
  EXPECT_EQ(sim.sensorDecimation(), 16);
  EXPECT_TRUE(sim.truthState().p.isApprox(c.initPosition()));
  int imu = 0, camera = 0, range = 0;
  for (int i = 0; i < 96; ++i) {  // 0.1 s disarmed: no IMU, camera and rangefinder run
    const auto out = sim.step();
    imu += out.imu;
    camera += out.camera;
    range += out.range;
  }
  EXPECT_EQ(imu, 0);
  EXPECT_EQ(camera, 5);  // rendered at steps 16, 32, ..., 96, each arriving one frame (16 steps) later
  EXPECT_EQ(range, 6);
  EXPECT_FALSE(sim.referee().started());
  arm(sim);
  EXPECT_TRUE(sim.truthState().p.isApprox(c.initPosition()));  // it did not move before arming
  imu = camera = range = 0;
  size_t markers = 0;
  for (int i = 0; i < 960; ++i) {
    const auto out = sim.step();
    imu += out.imu;
    camera += out.camera;
    range += out.range;
    if (out.camera) markers = std::max(markers, out.markers.size());
    ASSERT_FALSE(out.finished);
  }
  EXPECT_EQ(imu, 960);
  EXPECT_EQ(camera, 60);
  EXPECT_EQ(range, 60);
  EXPECT_TRUE(sim.referee().started());
  EXPECT_GE(markers, 4u);  // Gate10 is straight ahead of the start
  EXPECT_FALSE(sim.setCommand(cmd(-1)));
  EXPECT_FALSE(sim.setCommand(cmd(std::nan(""))));
  EXPECT_EQ(sim.invalidCommands(), 2);
}

TEST(Simulator, BeaconsArriveAfterTheCameraLatencyStampedWithTheRenderTime) {
  // A frame rendered at t arrives camera.latency later, stamped t, with the markers of the pose at t:
  // the same markers the zero-latency simulator delivers at t (same seed, same flight).
  const Course c = nominalCourse();
  SimParams late = loadSim(), at_once = loadSim();
  late.camera.latency = 1.0 / 60.0;  // one frame = 16 steps (the default)
  at_once.camera.latency = 0.0;
  Simulator now(at_once, c, 3), delayed(late, c, 3);
  arm(now);
  arm(delayed);
  std::vector<std::pair<double, size_t>> sent, got;  // (stamp, markers)
  std::vector<double> arrival;
  for (int i = 0; i < 960; ++i) {
    const auto a = now.step(), b = delayed.step();
    if (a.camera) {
      EXPECT_EQ(a.camera_stamp, now.time());  // no latency: stamped now
      sent.push_back({a.camera_stamp, a.markers.size()});
    }
    if (b.camera) {
      got.push_back({b.camera_stamp, b.markers.size()});
      arrival.push_back(delayed.time());
    }
  }
  std::map<double, size_t> rendered(sent.begin(), sent.end());
  ASSERT_EQ(got.size(), 60u);  // the first one was rendered during arming
  int matched = 0;
  for (size_t k = 0; k < got.size(); ++k) {
    EXPECT_NEAR(arrival[k] - got[k].first, 16 * late.vehicle.dt, 1e-9);  // one frame late
    auto it = rendered.find(got[k].first);                             // stamped with a render time
    if (it == rendered.end()) continue;
    EXPECT_EQ(got[k].second, it->second);  // the markers of the pose at that time
    ++matched;
  }
  EXPECT_EQ(matched, 59);
  EXPECT_GT(sent.front().second, 0u);
}

TEST(Simulator, CameraLatencyIsOptionalAndRangeChecked) {
  const std::string base = "camera: {width: 1024, height: 768, fx: 548.4, fy: 548.4, cx: 512, cy: 384, rate: 60, "
                           "pixel_noise_std: 0, dropout_probability: 0, mislabel_probability: 0";
  EXPECT_EQ(CameraParams::fromYaml(YamlFile::fromString(base + "}", "v.yaml")).latency, 0.0);  // absent: none
  EXPECT_DOUBLE_EQ(CameraParams::fromYaml(YamlFile::fromString(base + ", latency: 0.02}", "v.yaml")).latency, 0.02);
  const std::string e = errorOf([&] { CameraParams::fromYaml(YamlFile::fromString(base + ", latency: 2.5}", "v.yaml")); });
  EXPECT_TRUE(contains(e, "v.yaml") && contains(e, "camera.latency") && contains(e, "2.5")) << e;
}

TEST(Simulator, ImuAndRangefinderStatisticsAtHover) {
  const Course c = twoGateCourse();
  Simulator sim(loadSim(), c, 7);
  arm(sim);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), var = Eigen::Vector3d::Zero();
  double rmean = 0, rvar = 0;
  int n = 0, nr = 0;
  std::vector<Eigen::Vector3d> acc;
  std::vector<double> ranges;
  const double y0 = sim.truthState().p.y();
  for (int i = 0; i < 20 * 960; ++i) {
    // The gyro noise reaches the rate loop (as in FlightGoggles): hold the hover with the test pilot.
    if (i % 4 == 0) sim.setCommand(pilot(sim.truthState(), 2.0, y0, 0.0));
    const auto out = sim.step();
    ASSERT_TRUE(out.imu);
    acc.push_back(out.imu_sample.accel);
    if (out.range) ranges.push_back(out.range_value);
  }
  for (const auto& a : acc) mean += a / acc.size();
  for (const auto& a : acc) var += (a - mean).cwiseAbs2() / acc.size();
  for (double r : ranges) rmean += r / ranges.size();
  for (double r : ranges) rvar += (r - rmean) * (r - rmean) / ranges.size();
  n = acc.size();
  nr = ranges.size();
  EXPECT_NEAR(mean.z(), 9.81, 0.01);
  EXPECT_NEAR(var.x(), 0.005, 0.0005);
  EXPECT_NEAR(var.z(), 0.005, 0.0005);
  EXPECT_NEAR(sim.truthState().p.z(), 2.0, 0.01);
  EXPECT_NEAR(rmean, 2.0, 0.01);  // hovering at the start altitude, body -z straight down
  EXPECT_NEAR(rvar, 0.009, 0.002);
  std::printf("[ sensors ] %d IMU samples, %d ranges: accel var %.5f, range mean %.4f var %.5f\n", n, nr, var.x(),
              rmean, rvar);
}

TEST(Simulator, RangefinderInFlightGogglesConvention) {
  // FlightGoggles publishes -(d + noise) along -z of uav/imu, and -21 m when nothing is within 20 m.
  EXPECT_DOUBLE_EQ(flightgogglesRange(2.0, 20.0), -2.0);
  EXPECT_DOUBLE_EQ(flightgogglesRange(0.0, 20.0), 0.0);
  EXPECT_DOUBLE_EQ(flightgogglesRange(std::numeric_limits<double>::infinity(), 20.0), -21.0);
  // And back, as the racer reads it (float32 on the wire): the distance, +inf for nothing, NaN kept.
  EXPECT_NEAR(rangeFromFlightGoggles(static_cast<float>(flightgogglesRange(3.7, 20.0)), 20.0), 3.7, 1e-6);
  EXPECT_EQ(rangeFromFlightGoggles(static_cast<float>(flightgogglesRange(INFINITY, 20.0)), 20.0), INFINITY);
  EXPECT_TRUE(std::isnan(rangeFromFlightGoggles(NAN, 20.0)));
  // In flight: the simulator's reading (>= 0) maps to its negative, never to a positive value.
  const Course c = twoGateCourse();
  Simulator sim(loadSim(), c, 7);
  arm(sim);
  int n = 0;
  for (int i = 0; i < 960; ++i) {
    const auto out = sim.step();
    if (!out.range) continue;
    ++n;
    EXPECT_NEAR(flightgogglesRange(out.range_value, sim.params().range_max), -2.0, 0.5);
  }
  EXPECT_EQ(n, 60);
}

TEST(Simulator, FlyingThroughTheOpeningsCompletesTheCourse) {
  const Course c = twoGateCourse(0.0, "fly");
  Simulator sim(loadSim(), c, 1);
  arm(sim);
  Simulator::StepOutput out;
  while (!out.finished && sim.time() < 20) {
    sim.setCommand(pilot(sim.truthState(), 2.0, 0.0, 4.0));
    out = sim.step();
  }
  EXPECT_EQ(sim.referee().outcome(), Referee::Outcome::Completed);
  EXPECT_EQ(sim.referee().gatesPassed(), 2);
  EXPECT_NEAR(sim.truthState().p.x(), 20.0, 0.3);  // completes at GateB's plane - gate_width
  EXPECT_GT(sim.referee().score(), 0);
  EXPECT_GT(sim.referee().maxSpeed(), 2.5);
  // Once finished nothing moves.
  const Eigen::Vector3d p = sim.truthState().p;
  EXPECT_TRUE(sim.step().finished);
  EXPECT_EQ(sim.truthState().p, p);
}

TEST(Simulator, TouchingAFrameIsACollision) {
  const Course c = twoGateCourse(1.1, "bar");  // in line with GateA's right bar
  Simulator sim(loadSim(), c, 1);
  arm(sim);
  Simulator::StepOutput out;
  bool collided = false;
  while (!out.finished && sim.time() < 20) {
    sim.setCommand(pilot(sim.truthState(), 2.0, 1.1, 3.0));
    out = sim.step();
    collided |= out.collision;
  }
  EXPECT_TRUE(collided);
  EXPECT_EQ(sim.referee().outcome(), Referee::Outcome::Collision);
  EXPECT_EQ(sim.referee().collisionWith(), "GateA");
  EXPECT_NEAR(sim.truthState().p.x(), 10 - 0.1 - 0.15, 0.05);  // sphere meets the bar's front face
  EXPECT_DOUBLE_EQ(sim.referee().score(), 0.0);
}

TEST(Simulator, FallingOntoTheGroundIsACollision) {
  const Course c = twoGateCourse(0.0, "fall");
  Simulator sim(loadSim(), c, 1);
  arm(sim);
  sim.setCommand(cmd(0.0));
  Simulator::StepOutput out;
  while (!out.finished && sim.time() < 10) out = sim.step();
  EXPECT_EQ(sim.referee().outcome(), Referee::Outcome::Collision);
  EXPECT_EQ(sim.referee().collisionWith(), "ground");
  EXPECT_NEAR(sim.truthState().p.z(), 0.15, 0.02);
}

TEST(Simulator, SameSeedSameRun) {
  const Course c = nominalCourse();
  Simulator a(loadSim(true), c, 11), b(loadSim(true), c, 11), d(loadSim(true), c, 12);
  for (Simulator* s : {&a, &b, &d}) {
    arm(*s);
    for (int i = 0; i < 960; ++i) s->step();
  }
  EXPECT_EQ(a.truthState().p, b.truthState().p);
  EXPECT_NE(a.truthState().p, d.truthState().p);
  const auto oa = a.step(), ob = b.step();
  EXPECT_EQ(oa.imu_sample.accel, ob.imu_sample.accel);
}

TEST(Simulator, InterruptEndsTheRun) {
  Simulator sim(loadSim(), twoGateCourse(0.0, "int"), 1);
  arm(sim);
  sim.step();
  sim.interrupt();
  EXPECT_TRUE(sim.step().finished);
  EXPECT_EQ(sim.referee().outcome(), Referee::Outcome::Interrupted);
}
