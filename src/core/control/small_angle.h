// Small-angle (linear) controller: PD position loop on the model linearised at hover (thesis 4.16-4.21), attitude
// loop with rate output (4.35-4.37).
#pragma once
#include "control/controller.h"

namespace dr {

struct SmallAngleParams {
  Eigen::Vector3d kp = Eigen::Vector3d::Zero();          // 1/s^2, position gain per world axis
  Eigen::Vector3d kd = Eigen::Vector3d::Zero();          // 1/s, velocity gain per world axis
  Eigen::Vector3d k_attitude = Eigen::Vector3d::Zero();  // 1/s, roll, pitch, yaw angle -> rate
  double max_tilt = 0.6;          // rad, |(phi_des, theta_des)| (the linear model's range; also
                                  // capped by ControlLimits::max_tilt)
  bool feedforward = false;       // Euler-rate feed-forward from the reference jerk and yaw rate
  bool drag_feedforward = false;  // + c |v_T| v_T in the commanded acceleration
  double inner_loop_boost = 1.0;  // boostRateCommand's boost (control/limits.h), 1 = off
  static SmallAngleParams fromYaml(const YamlFile& section);  // config/controller.yaml: small_angle
};

// Inversion of the hover-linearised model (thesis 4.19-4.21): commanded acceleration a (m/s^2, world) and yaw ->
// (u1 [N], phi_des, theta_des [rad]); ZYX Euler angles, body x forward, y left, z up.
Eigen::Vector3d smallAngleInversion(const Eigen::Vector3d& a, double yaw, double mass, double g);

// ZYX Euler angles (roll, pitch, yaw) of a rotation R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d eulerZYX(const Eigen::Matrix3d& R);

class SmallAngleController : public Controller {
 public:
  SmallAngleController(const SmallAngleParams& params, const ControlLimits& limits)
      : params_(params), limits_(limits) {}
  RateThrustCommand compute(const VehicleState& state, const FlatReference& ref) override;
  std::string name() const override { return "small_angle"; }
  const ControlLimits& limits() const override { return limits_; }
  const SmallAngleParams& params() const { return params_; }

 private:
  SmallAngleParams params_;
  ControlLimits limits_;
};

}  // namespace dr
