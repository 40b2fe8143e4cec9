// The estimator stage: sensor samples in, odometry out, at the times the node graph publishes it.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "estimation/state_estimator.h"

namespace dr {

// What nav_msgs/Odometry carries: the state without its acceleration, with the pose covariance [p world, attitude
// body] and the twist covariance [v world, w body].
struct Odometry {
  VehicleState state;
  StateEstimator::Mat6 pose_covariance = StateEstimator::Mat6::Zero();
  StateEstimator::Mat6 twist_covariance = StateEstimator::Mat6::Zero();
};

class EstimatorStage {
 public:
  explicit EstimatorStage(const StateEstimatorParams& params) : estimator_(params) {}

  // Each input returns the odometry it makes due: one per IMU sample; before the IMU starts, one per pose in
  // pose_differencing (the pose sensor's poses are late: ekf and vio publish at the ticks); there a pose that
  // repeats the last one before the IMU starts (a simulator waiting for its first command) is answered again.
  // dropped(): whether the input was refused (not finite, not newer).
  std::optional<Odometry> imu(double t, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro);
  std::optional<Odometry> pose(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                               const StateEstimator::Mat6& covariance = StateEstimator::Mat6::Zero());
  // A lockstep control tick: the odometry at t unless one went out at t.
  std::optional<Odometry> tick(double t);
  // A realtime clock tick before the IMU starts: the odometry at t, also again at the same t (a simulator that
  // waits for its first command holds its clock, and a node that subscribes late must still get one).
  std::optional<Odometry> clock(double t) { return imu_seen_ ? std::nullopt : at(t); }
  // vio: the camera, the gate map and the start pose at rest; then beacon frames and ranges (m along body -z).
  void startVio(const CameraIntrinsics& camera, const Eigen::Isometry3d& T_body_camera,
                const std::vector<VioEkf::MapGate>& gates, double t, const Eigen::Vector3d& p,
                const Eigen::Quaterniond& q) {
    estimator_.startVio(camera, T_body_camera, gates, t, p, q);
  }
  // ekf: the start pose at rest at t, before the first pose.
  void startEkf(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) { estimator_.startEkf(t, p, q); }
  void markers(double t, const std::vector<MarkerPixel>& markers) { estimator_.onMarkers(t, markers); }
  void range(double t, double range) { estimator_.onRange(t, range); }

  bool dropped() const { return dropped_; }
  bool imuStarted() const { return imu_seen_; }
  // Why the last odometry due was not given ("" when it was, or before the first input).
  const std::string& why() const { return why_; }
  const StateEstimator& estimator() const { return estimator_; }

 private:
  std::optional<Odometry> at(double t);
  StateEstimator estimator_;
  bool imu_seen_ = false, dropped_ = false;
  double last_pose_t_ = -1e300, last_out_ = -1e300;
  std::string why_;
};

}  // namespace dr
