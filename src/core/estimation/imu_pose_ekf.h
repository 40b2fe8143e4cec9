// Error-state EKF propagated with the IMU (specific force, body rates), corrected with a noisy, delayed pose
// (position, attitude); state and error state as imu_step.h's. Every IMU step is kept in a short buffer (state,
// covariance, sample): a pose stamped t_m corrects the buffered state at t_m, the steps after it are propagated again.
#pragma once
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <string>

#include "estimation/imu_step.h"

namespace dr {

struct ImuPoseEkfParams {
  double accel_variance = 0;       // (m/s^2)^2, accelerometer white noise per sample
  double gyro_variance = 0;        // (rad/s)^2, gyro white noise per sample
  double linear_process_noise = 0; // (m/s)^2/s, unmeasured velocity noise (FlightGoggles' process noise)
  double accel_bias_walk = 0;      // (m/s^2)^2/s
  double gyro_bias_walk = 0;       // (rad/s)^2/s
  double init_velocity_std = 0;    // m/s, at initialisation (vehicle assumed at rest)
  double init_accel_bias_std = 0;  // m/s^2
  double init_gyro_bias_std = 0;   // rad/s
  double start_position_std = 0;   // m, of the known start pose (setStart)
  double start_attitude_std = 0;   // rad, per axis
  double gravity = 0;              // m/s^2
  double buffer_duration = 0;      // s, how old a pose may be and still be applied in the past
  double max_imu_dt = 0;           // s, a larger gap between IMU samples is not integrated
  // Mahalanobis gate of a pose, for faults (a pose metres off its 5 cm noise gives ~1e4; a tight gate rejects the
  // start-up transient): a squared normalised innovation (6 dof) above pose_gate_chi2 is rejected; after
  // pose_gate_resets consecutive rejections the filter re-initialises from the pose (it had diverged).
  double pose_gate_chi2 = 1e4;
  int pose_gate_resets = 20;
  bool compensate_latency = true;  // false: apply each pose to the newest state (ignore delay)
};

class ImuPoseEkf {
 public:
  using Params = ImuPoseEkfParams;
  using Mat15 = Eigen::Matrix<double, 15, 15>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;

  struct State {
    double t = 0;
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    Eigen::Vector3d ba = Eigen::Vector3d::Zero(), bg = Eigen::Vector3d::Zero();
    Mat15 P = Mat15::Zero();
    Eigen::Vector3d f = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();  // IMU sample at t
    bool has_imu = false;
  };

  explicit ImuPoseEkf(const Params& params);

  // IMU sample at t: propagates from the previous sample to t (zero-order hold of the previous sample: the
  // specific force the vehicle had over that interval). False (ignored) if not initialised, not finite or not newer.
  bool onImu(double t, const Eigen::Vector3d& accel_body, const Eigen::Vector3d& gyro_body, std::string* why = nullptr);
  // Pose sampled at t with covariance of [position, body attitude error] (6x6); without a start pose (setStart)
  // the first initialises the filter.
  bool onPose(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Mat6& R,
              std::string* why = nullptr);

  // The pose the vehicle rests at until its first IMU sample (the course's start pose), known at t: it initialises
  // the filter at once, with start_position_std and start_attitude_std, and stands in for the poses measured before
  // that sample.
  void setStart(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q);
  bool initialized() const { return !buffer_.empty(); }
  void reset() {  // the next pose initialises again (from itself: the start pose is for the start)
    buffer_.clear();
    have_start_ = false;
  }
  const State& current() const { return buffer_.back(); }  // requires initialized()
  uint64_t gated_poses() const { return gated_poses_; }  // rejected by the Mahalanobis gate
  uint64_t resets() const { return resets_; }            // re-initialisations after divergence

 private:
  void propagate(const State& s, double t_next, State* out) const;  // one step with s's IMU sample
  // Returns the squared normalised innovation; applies the correction only if it is <= max_nis.
  double correct(State* s, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Mat6& R, double max_nis) const;
  // The state at rest at t: the start pose if set, else the pose p, q with covariance R.
  State atRest(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Mat6& R) const;
  static bool finite(const State& s);
  Params params_;
  std::deque<State> buffer_;
  bool have_start_ = false;
  Eigen::Vector3d start_p_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond start_q_ = Eigen::Quaterniond::Identity();
  uint64_t gated_poses_ = 0, resets_ = 0;
  int consecutive_gated_ = 0;
};

}  // namespace dr
