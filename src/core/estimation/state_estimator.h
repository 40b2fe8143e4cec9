// Vehicle state estimator, three modes (config/estimator.yaml `mode`):
//  - pose_differencing (thesis): ground-truth pose in and out; velocity from its change over time through
//    an alpha-beta filter; body rates from the IMU gyro; acceleration from the accelerometer.
//  - ekf: the IMU and a noisy, delayed pose (estimation/imu_pose_ekf.h).
//  - vio: IMU, IR beacons and rangefinder, the race gates' offsets estimated jointly (estimation/vio_ekf.h),
//    from the known start pose (startVio).
// Each reports state() false until initialised and when an input stream stops (stale_timeout).
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "common/config.h"
#include "common/types.h"
#include "estimation/imu_pose_ekf.h"
#include "estimation/vio_ekf.h"

namespace dr {

// Timestamps of one input stream: a sample is taken when it moves the stream's time forward by at most
// max_jump. One stamp far ahead (a forged or corrupt message) is dropped and does not block the good
// samples after it; a stream whose clock really moved (a restart, a jump back) is re-based once
// `confirm` consecutive samples agree on the new time.
class StreamClock {
 public:
  enum class Verdict { Accept, Rebase, Reject };
  explicit StreamClock(double max_jump = 1.0, int confirm = 3) : max_jump_(max_jump), confirm_(confirm) {}
  Verdict check(double t);

 private:
  double max_jump_;
  int confirm_;
  bool started_ = false;
  double last_ = 0, candidate_ = 0;
  int candidates_ = 0;
};

// A pose farther than this from the arena origin, or a pose jump faster than this, is not a pose.
constexpr double kMaxPoseSpeed = 200.0;  // m/s

struct StateEstimatorParams {
  enum class Mode { PoseDifferencing, Ekf, Vio };
  Mode mode = Mode::PoseDifferencing;
  double stale_timeout = 0;  // s, an input older than this makes state() false
  // pose_differencing: alpha-beta filter x += alpha r, v += beta / dt r (r = pose innovation).
  double alpha = 0, beta = 0;
  double max_pose_gap = 0;   // s, a larger gap between poses restarts the velocity filter
  // pose_differencing's reported covariance, per axis std: position, attitude, velocity, rate.
  double position_std = 0, attitude_std = 0, velocity_std = 0, rate_std = 0;
  ImuPoseEkfParams ekf;
  double pose_position_std = 0;  // m, ekf: used when a pose comes without covariance
  double pose_attitude_std = 0;  // rad
  VioEkfParams vio;

  // estimator: config/estimator.yaml; vehicle: config/vehicle/flightgoggles.yaml (IMU noise,
  // process noise, gravity). `mode` overrides the file's mode if not empty.
  static StateEstimatorParams fromYaml(const YamlFile& estimator, const YamlFile& vehicle,
                                       const std::string& mode = "");
};

class StateEstimator {
 public:
  using Params = StateEstimatorParams;
  using Mat6 = Eigen::Matrix<double, 6, 6>;

  explicit StateEstimator(const Params& params);

  // Inputs; bad ones (not finite, not newer) are dropped and counted. Returns false if dropped.
  bool onImu(double t, const Eigen::Vector3d& accel_body, const Eigen::Vector3d& gyro_body);
  // covariance: the sensor's, of [position (world), attitude (body rotation vector)]; all zero (the default)
  // means "not given" (the configured stds are used).
  bool onPose(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Mat6& covariance = Mat6::Zero());

  // vio: the camera, the gate map (nominal corners and perturbation bounds) and the start pose at rest.
  void startVio(const CameraIntrinsics& camera, const Eigen::Isometry3d& T_body_camera,
                const std::vector<VioEkf::MapGate>& gates, double t, const Eigen::Vector3d& p,
                const Eigen::Quaterniond& q, const Eigen::Vector3d& v = Eigen::Vector3d::Zero());
  bool onMarkers(double t, const std::vector<MarkerPixel>& markers);  // vio; false if not used
  bool onRange(double t, double range);  // vio; m along body -z (+inf: nothing in range)
  const VioEkf* vio() const { return vio_.get(); }  // null unless started
  // ekf: the start pose at rest at t (ImuPoseEkf::setStart): the state from t on, before any pose (on the IMU
  // alone for at most stale_timeout).
  void startEkf(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q);

  // State at the newest input time; false (and the reason) until initialised or when stale.
  bool state(VehicleState* out) const { return state(latestInput(), out); }
  // Same, judging staleness at `now` (e.g. the node's clock when inputs may have stopped).
  bool state(double now, VehicleState* out, std::string* why = nullptr) const;
  std::string reason() const;  // why state() is false now ("" if it is true)

  // Covariances of the last state(): pose [p world, attitude body], twist [v world, w body].
  Mat6 poseCovariance() const;
  Mat6 twistCovariance() const;
  // EKF only: full 15x15 error covariance [dp dv dtheta dba dbg] (zero in pose_differencing).
  Eigen::Matrix<double, 15, 15> covariance() const;

  double latestInput() const;
  uint64_t droppedInputs() const { return dropped_; }
  uint64_t rebases() const { return rebases_; }  // input clocks re-based after a real jump
  const Params& params() const { return params_; }
  const ImuPoseEkf& ekf() const { return ekf_; }

 private:
  // The clock's verdict on an input at t (bad: rejected whatever its time); counts a rejected input as dropped, and
  // a re-based clock's input resets the EKF.
  StreamClock::Verdict admit(StreamClock* clock, double t, bool bad);
  Params params_;
  ImuPoseEkf ekf_;
  std::unique_ptr<VioEkf> vio_;
  double last_imu_t_ = -1, last_pose_t_ = -1, first_imu_t_ = -1;
  bool have_imu_ = false, have_pose_ = false;
  StreamClock imu_clock_, pose_clock_;
  uint64_t rebases_ = 0;
  Eigen::Vector3d accel_ = Eigen::Vector3d::Zero(), gyro_ = Eigen::Vector3d::Zero();
  uint64_t dropped_ = 0;
  // pose_differencing: the last pose (p_, q_) and the alpha-beta filter's position x_ and velocity v_
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero(), x_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
};

}  // namespace dr
