#include "race/estimator_stage.h"

namespace dr {

std::optional<Odometry> EstimatorStage::at(double t) {
  Odometry o;
  why_.clear();
  if (!(estimator_.latestInput() > -1e299)) return std::nullopt;  // nothing received yet
  if (!estimator_.state(t, &o.state, &why_)) return std::nullopt;
  o.state.t = t;
  o.state.a.setZero();
  o.pose_covariance = estimator_.poseCovariance();
  o.twist_covariance = estimator_.twistCovariance();
  last_out_ = t;
  return o;
}

std::optional<Odometry> EstimatorStage::imu(double t, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro) {
  dropped_ = !estimator_.onImu(t, accel, gyro);
  if (dropped_) return std::nullopt;
  imu_seen_ = true;
  return at(t);
}

std::optional<Odometry> EstimatorStage::pose(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                                             const StateEstimator::Mat6& covariance) {
  const bool pd = estimator_.params().mode == StateEstimatorParams::Mode::PoseDifferencing;
  const bool repeat = pd && !imu_seen_ && t == last_pose_t_;
  dropped_ = !estimator_.onPose(t, p, q, covariance) && !repeat;  // a repeat refused is answered again
  if (dropped_) return std::nullopt;
  last_pose_t_ = t;
  return imu_seen_ || !pd ? std::nullopt : at(t);
}

std::optional<Odometry> EstimatorStage::tick(double t) {
  return t <= last_out_ ? std::nullopt : at(t);
}

}  // namespace dr
