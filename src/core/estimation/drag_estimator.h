// The vehicle's drag coefficient c (a_drag = -c |v| v, world frame) from the IMU in flight. The rotors push along
// body z only, so the accelerometer's body x and y are the drag's alone: f_xy = -c (|v| R^T v)_xy, plus noise. The
// estimate is the least-squares c of these samples with a Gaussian prior (the configured coefficient).
#pragma once
#include <Eigen/Geometry>

namespace dr {

struct DragEstimatorParams {
  double prior = 0.0;      // 1/m, the configured c
  double prior_std = 0.0;  // 1/m, its 1-sigma (> 0)
  double force_std = 0.7;  // m/s^2, a sample's body-x/y specific force about the model: IMU and process noise (> 0)
  double step = 0.01;      // 1/m, planned() moves in whole steps from the prior (> 0)
  double hold = 0.5;       // s, a new step is taken once the estimate has called for it this long
};

class DragEstimator {
 public:
  explicit DragEstimator(const DragEstimatorParams& p);  // throws std::invalid_argument on a bound broken
  // An IMU specific force (body, m/s^2) with the drone's velocity (world) and attitude at its time; a sample that
  // is not finite is ignored.
  void add(const Eigen::Vector3d& accel_body, const Eigen::Vector3d& v, const Eigen::Quaterniond& q);
  double estimate() const { return (p_.prior / (p_.prior_std * p_.prior_std) + fu_) / info(); }
  double stdDev() const;
  double prior() const { return p_.prior; }
  // The drag a planner is to plan with at time t (s, not decreasing): the prior until the estimate is more than 3
  // standard deviations from it; then the estimate rounded to whole steps from the prior, taken once it has called
  // for the same step, more than 0.75 step from the drag planned, for `hold` s (each change re-times the plan: the
  // hysteresis and the hold keep it from following the estimate's transients, e.g. the take-off's).
  double planned(double t);

 private:
  double info() const;  // the posterior's information, 1/std^2
  DragEstimatorParams p_;
  double fu_ = 0.0, uu_ = 0.0;  // sums of -f.u and |u|^2 over the samples, each / force_std^2; u = (|v| R^T v)_xy
  double planned_, candidate_ = 0.0, since_ = 0.0;
  bool has_candidate_ = false;
};

}  // namespace dr
