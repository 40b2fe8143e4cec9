// Controller watchdog fail-safe (control/failsafe.h) flown on the simulator core: blind (no state:
// dead reckoning) from a tilted, fast, climbing state it levels out, stops the climb, hovers, then
// descends gently; with a state but no reference it holds the point, then descends to land_height.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "control/controller.h"
#include "control/failsafe.h"
#include "control/limits.h"
#include "dynamics/quadrotor.h"

using namespace dr;

namespace {
const std::string kVehicle = std::string(DR_SOURCE_DIR) + "/config/vehicle/flightgoggles.yaml";
const std::string kConfig = std::string(DR_SOURCE_DIR) + "/config/controller.yaml";

ControlLimits limits() { return ControlLimits::fromYaml(YamlFile::load(kVehicle), YamlFile::load(kConfig)); }
FailSafeParams params() { return FailSafeParams::fromYaml(YamlFile::load(kConfig)); }

// A drone in flight at p, v, rolled by `roll`, armed and settled into its rate loop.
Quadrotor flying(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double roll) {
  VehicleParams vp = VehicleParams::fromYaml(YamlFile::load(kVehicle));
  vp.process_noise = false;
  Quadrotor quad(vp, 3);
  quad.reset(p, Eigen::Quaterniond::Identity(), 0.0);
  while (quad.time() < quad.params().reset_timeout) quad.step();
  Quadrotor::State s = quad.state();
  s.v = v;
  s.q = Eigen::Quaterniond(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  quad.setState(s);
  RateThrustCommand arm;
  arm.t = quad.time();
  arm.thrust = 12.0;
  quad.setCommand(arm);
  quad.step();
  return quad;
}

double tiltOf(const Eigen::Quaterniond& q) { return std::acos(std::clamp(q.toRotationMatrix()(2, 2), -1.0, 1.0)); }
}  // namespace

TEST(FailSafe, BlindLevelsHoversThenDescendsGently) {
  Quadrotor quad = flying({0, 0, 6}, {12, 3, 2}, 0.5);  // 29 deg roll, 12 m/s, climbing 2 m/s
  const ControlLimits lim = limits();
  const FailSafeParams fp = params();
  FailSafe fs(fp, lim);
  const VehicleState last = quad.vehicleState();  // the last state the controller saw
  const double t0 = quad.time();
  double max_tilt_late = 0, min_z = 1e9, max_vz_late = 0, z_at_hover_end = 0;
  while (quad.time() < t0 + 12.0) {
    if (quad.state().p.z() <= 0.05) break;  // on the floor
    RateThrustCommand c = fs.blind(quad.time(), last);
    ASSERT_TRUE(isValid(c));
    EXPECT_GE(c.thrust, lim.min_thrust - 1e-9);
    EXPECT_LE(c.thrust, lim.max_thrust + 1e-9);
    quad.setCommand(c);
    for (int k = 0; k < 4; ++k) quad.step();  // 240 Hz control
    const double el = quad.time() - t0;
    min_z = std::min(min_z, quad.state().p.z());
    if (el > 0.8) max_tilt_late = std::max(max_tilt_late, tiltOf(quad.state().q));
    if (el > 0.8 && el < fp.hover_time) max_vz_late = std::max(max_vz_late, std::abs(quad.state().v.z()));
    if (std::abs(el - fp.hover_time) < 0.003) z_at_hover_end = quad.state().p.z();
  }
  EXPECT_LT(max_tilt_late * 180 / M_PI, 6.0) << "level within 0.8 s, and stays level";
  EXPECT_LT(max_vz_late, 0.6) << "the climb is stopped: level hover";
  EXPECT_GT(min_z, -0.01);
  EXPECT_GT(z_at_hover_end, 5.5) << "no drop while levelling";
  // The descent: below hover height, at about descent_speed, and touching down slowly.
  EXPECT_LT(quad.state().p.z(), z_at_hover_end - 2.0);
  EXPECT_LT(std::abs(quad.state().v.z()), 1.5) << "touch-down speed " << quad.state().v.z();
}

TEST(FailSafe, HoldsThePointThenDescendsToLandHeight) {
  Quadrotor quad = flying({2, -1, 4}, {0, 0, 0}, 0.0);
  const ControlLimits lim = limits();
  const FailSafeParams fp = params();
  auto ctrl = makeController("geometric", YamlFile::load(kConfig), lim);
  FailSafe fs(fp, lim);
  const double t0 = quad.time();
  double max_dev_hover = 0;
  while (quad.time() < t0 + fp.hover_time + 4.0 / fp.descent_speed + 2.0) {
    const VehicleState s = quad.vehicleState();
    const FlatReference r = fs.hold(quad.time(), s);
    quad.setCommand(ctrl->compute(s, r));
    for (int k = 0; k < 4; ++k) quad.step();
    if (quad.time() - t0 < fp.hover_time) max_dev_hover = std::max(max_dev_hover, (quad.state().p - Eigen::Vector3d(2, -1, 4)).norm());
  }
  EXPECT_LT(max_dev_hover, 0.1);
  EXPECT_NEAR(quad.state().p.z(), fp.land_height, 0.1);
  EXPECT_NEAR(quad.state().p.x(), 2.0, 0.1);
  EXPECT_LT(quad.state().v.norm(), 0.2);
}

TEST(FailSafe, ConfigErrorsNameTheKey) {
  YAML::Node root = YAML::Clone(YAML::LoadFile(kConfig));
  root["failsafe"]["descent_speed"] = -1.0;
  const YamlFile bad(root, "bad_controller.yaml", "");
  try {
    FailSafeParams::fromYaml(bad);
    FAIL() << "negative descent speed accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("descent_speed"), std::string::npos) << e.what();
  }
}
