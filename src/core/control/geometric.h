// Large-angle geometric controller on SO(3) (Mellinger & Kumar 2011; thesis 4.26-4.32, 4.38 for the rate output),
// with flatness feed-forward rates.
#pragma once
#include "control/controller.h"

namespace dr {

struct GeometricParams {
  Eigen::Vector3d kp = Eigen::Vector3d::Zero();   // 1/s^2, position gain per world axis
  Eigen::Vector3d kv = Eigen::Vector3d::Zero();   // 1/s, velocity gain per world axis
  Eigen::Vector3d k_r = Eigen::Vector3d::Zero();  // 1/s, attitude error -> body rate (x, y, z)
  bool feedforward = true;        // omega_T from differential flatness (thesis 3.2)
  bool drag_feedforward = false;  // + m c |v_T| v_T in F_des, and its rate in the jerk
  double inner_loop_boost = 1.0;  // boostRateCommand's boost (control/limits.h), 1 = off
  static GeometricParams fromYaml(const YamlFile& section);  // config/controller.yaml: geometric
};

class GeometricController : public Controller {
 public:
  GeometricController(const GeometricParams& params, const ControlLimits& limits) : params_(params), limits_(limits) {}
  RateThrustCommand compute(const VehicleState& state, const FlatReference& ref) override;
  std::string name() const override { return "geometric"; }
  const ControlLimits& limits() const override { return limits_; }
  const GeometricParams& params() const { return params_; }

  // Intermediate quantities of the last compute() (for tests): the desired attitude.
  struct Debug {
    Eigen::Matrix3d R_des = Eigen::Matrix3d::Identity();
  };
  const Debug& debug() const { return debug_; }

 private:
  GeometricParams params_;
  ControlLimits limits_;
  Debug debug_;
};

}  // namespace dr
