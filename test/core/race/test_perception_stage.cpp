// The perception stage: a frame is seen from the pose at its render time, carried from the nearest odometry.
#include <gtest/gtest.h>

#include "common/so3.h"
#include "race/perception_stage.h"

using namespace dr;

namespace {
const std::string kDir = std::string(DR_SOURCE_DIR) + "/config/";
}  // namespace

// Realtime: frames come 4 IMU steps before the odometry of their stamp, the drone turning at 1.5 rad/s 25 m in
// front of a gate. Seen from the nearest odometry held, each view is 6 mrad off (the estimate ends 0.16 m wrong);
// carried by the odometry's velocity and body rate over the gap, every view agrees.
TEST(PerceptionStage, FrameSeenFromThePoseCarriedToItsStamp) {
  const auto nominal = loadNominalGates(YamlFile::load(alphapilotFile("nominal_gate_locations.yaml")));
  const CameraIntrinsics camera =
      CameraIntrinsics::fromYaml(YamlFile::load(kDir + "vehicle/flightgoggles.yaml").child("camera"));
  PerceptionStage stage(GatePerception(GatePerceptionParams::fromYaml(YamlFile::load(kDir + "perception.yaml")),
                                       camera, defaultBodyToCamera(), nominal, {"Gate2"}));
  const GateCorners& gate = nominal.at("Gate2");
  const Eigen::Vector3d c = (gate[0] + gate[1] + gate[2] + gate[3]) / 4.0;
  const Eigen::Vector3d n = (gate[1] - gate[0]).cross(gate[2] - gate[1]).normalized();
  const Eigen::Vector3d normal = Eigen::Vector3d(n.x(), n.y(), 0).normalized();  // the gates stand upright
  // The drone 25 m before the gate on whichever side, drifting sideways at 2 m/s and turning about z at 1.5 rad/s
  // through +-0.15 rad of facing it.
  const Eigen::Vector3d p0 = c - 25.0 * normal, v(-2.0 * normal.y(), 2.0 * normal.x(), 0.0);
  const double yaw0 = std::atan2(normal.y(), normal.x()), rate = 1.5, dt = 1.0 / 960.0;
  auto stateAt = [&](double t) {
    VehicleState s;
    s.t = t;
    s.p = p0 + v * t;
    s.v = v;
    s.q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw0 - 0.15 + rate * t, Eigen::Vector3d::UnitZ()));
    s.w = Eigen::Vector3d(0, 0, rate);
    return s;
  };
  for (int k = 0; k < 12; ++k) {  // 12 frames at 60 Hz, 0.2 s
    const double t = (16 * k + 4) * dt;
    Odometry o;
    o.state = stateAt(t - 4 * dt);  // the newest odometry when the frame comes
    stage.odometry(o);
    const VehicleState s = stateAt(t);
    Eigen::Isometry3d T_wb = Eigen::Isometry3d::Identity();
    T_wb.linear() = s.q.toRotationMatrix();
    T_wb.translation() = s.p;
    const auto markers = projectMarkers(camera, T_wb * defaultBodyToCamera(), "Gate2", gate);
    ASSERT_EQ(markers.size(), 4u) << "frame " << k;
    EXPECT_TRUE(stage.beacons(t, markers));
  }
  const auto* e = stage.perception().estimate("Gate2");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->accepted, 12u);
  EXPECT_LT((e->center - c).norm(), 0.02);
}
