#include "estimation/state_estimator.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "common/gate_corners.h"
#include "common/so3.h"

namespace dr {

StateEstimatorParams StateEstimatorParams::fromYaml(const YamlFile& file, const YamlFile& vehicle,
                                                    const std::string& mode) {
  StateEstimatorParams p;
  const YamlFile y = file.child("state_estimator");
  const std::string m = mode.empty() ? y.getEnum("mode", {"pose_differencing", "ekf", "vio"}) : mode;
  if (m == "pose_differencing") p.mode = Mode::PoseDifferencing;
  else if (m == "ekf") p.mode = Mode::Ekf;
  else if (m == "vio") p.mode = Mode::Vio;
  else throw ConfigError(y.where("mode") + ": estimator mode '" + m + "' is not one of pose_differencing, ekf, vio");
  p.stale_timeout = y.getDouble("stale_timeout", 1e-3, 10.0);

  const YamlFile d = y.child("pose_differencing");
  p.alpha = d.getDouble("alpha", 1e-3, 1.0);
  p.beta = d.getDouble("beta", 1e-4, 2.0);
  p.max_pose_gap = d.getDouble("max_pose_gap", 1e-3, 10.0);
  p.position_std = d.getDouble("position_std", 0.0, 10.0);
  p.attitude_std = d.getDouble("attitude_std_deg", 0.0, 90.0) * kDeg;
  p.velocity_std = d.getDouble("velocity_std", 0.0, 10.0);
  p.rate_std = d.getDouble("rate_std", 0.0, 10.0);

  const YamlFile e = y.child("ekf");
  const YamlFile imu = vehicle.child("imu");
  p.ekf.accel_variance = imu.getDouble("accelerometer_variance", 0.0, 100.0);
  p.ekf.gyro_variance = imu.getDouble("gyroscope_variance", 0.0, 100.0);
  p.ekf.linear_process_noise = e.getDouble("velocity_process_noise", 0.0, 100.0);
  p.ekf.gravity = vehicle.child("vehicle").getDouble("gravity", 9.0, 10.0);
  p.ekf.accel_bias_walk = e.getDouble("accel_bias_walk", 0.0, 1.0);
  p.ekf.gyro_bias_walk = e.getDouble("gyro_bias_walk", 0.0, 1.0);
  p.ekf.init_velocity_std = e.getDouble("init_velocity_std", 1e-4, 100.0);
  p.ekf.init_accel_bias_std = e.getDouble("init_accel_bias_std", 1e-6, 10.0);
  p.ekf.init_gyro_bias_std = e.getDouble("init_gyro_bias_std", 1e-6, 10.0);
  p.ekf.start_position_std = e.getDouble("start_position_std", 1e-6, 100.0);
  p.ekf.start_attitude_std = e.getDouble("start_attitude_std_deg", 1e-6, 90.0) * kDeg;
  p.ekf.buffer_duration = e.getDouble("buffer_duration", 0.0, 5.0);
  p.ekf.max_imu_dt = e.getDouble("max_imu_dt", 1e-4, 1.0);
  p.ekf.compensate_latency = e.getBool("compensate_latency");
  p.pose_position_std = e.getDouble("pose_position_std", 1e-6, 10.0);
  p.pose_attitude_std = e.getDouble("pose_attitude_std_deg", 1e-6, 90.0) * kDeg;

  const YamlFile v = y.child("vio");
  VioEkfParams& o = p.vio;
  o.imu.accel_variance = p.ekf.accel_variance;
  o.imu.gyro_variance = p.ekf.gyro_variance;
  o.imu.velocity_noise = v.getDouble("velocity_process_noise", 0.0, 100.0);
  o.imu.accel_bias_walk = v.getDouble("accel_bias_walk", 0.0, 1.0);
  o.imu.gyro_bias_walk = v.getDouble("gyro_bias_walk", 0.0, 1.0);
  o.gravity = p.ekf.gravity;
  o.init_position_std = v.getDouble("init_position_std", 1e-6, 100.0);
  o.init_attitude_std = v.getDouble("init_attitude_std_deg", 1e-6, 90.0) * kDeg;
  o.init_velocity_std = v.getDouble("init_velocity_std", 1e-6, 100.0);
  o.init_accel_bias_std = v.getDouble("init_accel_bias_std", 1e-6, 10.0);
  o.init_gyro_bias_std = v.getDouble("init_gyro_bias_std", 1e-6, 10.0);
  o.gate_prior_scale = v.getDouble("gate_prior_scale", 0.01, 10.0);
  o.pixel_std = v.getDouble("pixel_std", 1e-3, 100.0);
  o.pixel_noise_fixed = v.getEnum("pixel_noise", o.pixel_noise_fixed ? "fixed" : "estimated", {"estimated", "fixed"}) == "fixed";
  o.pixel_noise_prior_views = v.getDouble("pixel_noise_prior_views", o.pixel_noise_prior_views, 0.0, 1e6);
  o.model_pixel_std = v.getDouble("model_pixel_std", o.model_pixel_std, 0.0, 100.0);
  o.min_marker_depth = v.getDouble("min_marker_depth", 0.0, 100.0);
  o.chi2_scale = v.getDouble("chi2_scale", 0.01, 1e6);
  const YamlFile range = vehicle.child("rangefinder");
  o.range_variance = range.getDouble("variance", 1e-6, 100.0);
  o.range_max = range.getDouble("max_range", 1e-3, 1e4);
  o.range_max_tilt = v.getDouble("range_max_tilt_deg", 0.0, 89.0) * kDeg;
  o.range_gate_chi2 = v.getDouble("range_gate_chi2", 0.1, 1e6);
  o.buffer_duration = v.getDouble("buffer_duration", 0.0, 5.0);
  o.max_imu_dt = p.ekf.max_imu_dt;
  o.divergence_frames = v.getInt("divergence_frames", 1, 100000);
  o.gate_reset_frames = v.getInt("gate_reset_frames", 1, 100000);
  o.gate_refit_radius = v.getDouble("gate_refit_radius", 0.0, 100.0);
  o.max_position_std = v.getDouble("max_position_std", 1e-3, 1e3);
  return p;
}

StateEstimator::StateEstimator(const Params& params) : params_(params), ekf_(params.ekf) {
  if (!(params.stale_timeout > 0)) throw std::invalid_argument("stale_timeout must be > 0");
}

void StateEstimator::startVio(const CameraIntrinsics& camera, const Eigen::Isometry3d& T_body_camera,
                              const std::vector<VioEkf::MapGate>& gates, double t, const Eigen::Vector3d& p,
                              const Eigen::Quaterniond& q, const Eigen::Vector3d& v) {
  if (params_.mode != Params::Mode::Vio) throw std::logic_error("startVio: estimator mode is not vio");
  vio_ = std::make_unique<VioEkf>(params_.vio, camera, T_body_camera, gates);
  vio_->initialize(t, p, q, v);
}

void StateEstimator::startEkf(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (params_.mode != Params::Mode::Ekf) throw std::logic_error("startEkf: estimator mode is not ekf");
  ekf_.setStart(t, p, q);
}

bool StateEstimator::onMarkers(double t, const std::vector<MarkerPixel>& m) { return vio_ && vio_->onMarkers(t, m); }

bool StateEstimator::onRange(double t, double range) { return vio_ && vio_->onRange(t, range); }

StreamClock::Verdict StreamClock::check(double t) {
  if (!std::isfinite(t)) return Verdict::Reject;
  if (!started_ || (t > last_ && t - last_ <= max_jump_)) {
    started_ = true;
    last_ = t;
    candidates_ = 0;
    return Verdict::Accept;
  }
  // Off the stream's time: a candidate for a new time base if it continues the previous off sample.
  if (candidates_ > 0 && t > candidate_ && t - candidate_ <= max_jump_) ++candidates_;
  else candidates_ = 1;
  candidate_ = t;
  if (candidates_ < confirm_) return Verdict::Reject;
  last_ = t;
  candidates_ = 0;
  return Verdict::Rebase;
}

double StateEstimator::latestInput() const {
  if (vio_) return std::max(vio_->time(), have_imu_ ? last_imu_t_ : -1e300);
  const double t = std::max(have_imu_ ? last_imu_t_ : -1e300, have_pose_ ? last_pose_t_ : -1e300);
  return params_.mode == Params::Mode::Ekf && ekf_.initialized() ? std::max(t, ekf_.current().t) : t;
}

StreamClock::Verdict StateEstimator::admit(StreamClock* clock, double t, bool bad) {
  const StreamClock::Verdict v = bad ? StreamClock::Verdict::Reject : clock->check(t);
  if (v == StreamClock::Verdict::Reject) ++dropped_;
  if (v == StreamClock::Verdict::Rebase) {  // the input's clock really moved: start over from the next pose
    ++rebases_;
    ekf_.reset();
  }
  return v;
}

bool StateEstimator::onImu(double t, const Eigen::Vector3d& f, const Eigen::Vector3d& w) {
  const bool bad = !f.allFinite() || !w.allFinite() || f.norm() > kMaxSpecificForce || w.norm() > kMaxBodyRate;
  if (admit(&imu_clock_, t, bad) == StreamClock::Verdict::Reject) return false;
  if (params_.mode == Params::Mode::Vio) {
    if (!vio_ || !vio_->onImu(t, f, w)) ++dropped_;
  } else if (params_.mode == Params::Mode::Ekf) {
    // Without a start pose, before the first pose an IMU sample has no use, but is still received: it tells the
    // stream is alive.
    if (!ekf_.onImu(t, f, w) && ekf_.initialized()) ++dropped_;
  }
  accel_ = f;
  gyro_ = w;
  if (!have_imu_) first_imu_t_ = t;
  last_imu_t_ = t;
  have_imu_ = true;
  return true;
}

bool StateEstimator::onPose(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Mat6& cov) {
  const bool bad = !insideArena(p) || !q.coeffs().allFinite() || q.norm() < 0.5 || q.norm() > 2.0 || !cov.allFinite();
  const StreamClock::Verdict verdict = admit(&pose_clock_, t, bad);
  if (verdict == StreamClock::Verdict::Reject) return false;
  if (verdict == StreamClock::Verdict::Rebase) have_pose_ = false;  // restarts the velocity filter below
  const Eigen::Quaterniond qn = q.normalized();
  if (params_.mode == Params::Mode::Ekf) {
    Mat6 R = cov;
    if (R.isZero(0.0)) {
      R.topLeftCorner<3, 3>().diagonal().setConstant(std::pow(params_.pose_position_std, 2));
      R.bottomRightCorner<3, 3>().diagonal().setConstant(std::pow(params_.pose_attitude_std, 2));
    }
    if (!ekf_.onPose(t, p, qn, R)) {
      ++dropped_;
      return false;
    }
  } else {
    const double dt = t - last_pose_t_;
    const Eigen::Vector3d predicted = x_ + v_ * dt, r = p - predicted;
    // (Re)start with no velocity after a gap, or when the pose jumped faster than anything flies.
    if (!have_pose_ || dt > params_.max_pose_gap || r.norm() > kMaxPoseSpeed * dt) {
      x_ = p;
      v_.setZero();
    } else {  // alpha-beta filter on the position, per axis (the velocity is the filtered pose change)
      x_ = predicted + params_.alpha * r;
      v_ += (params_.beta / dt) * r;
    }
    p_ = p;
    q_ = qn;
  }
  last_pose_t_ = t;
  have_pose_ = true;
  return true;
}

bool StateEstimator::state(double now, VehicleState* out, std::string* why) const {
  auto stale = [&](const char* input, double last) {
    std::ostringstream s;
    s.precision(3);
    s << input << " stale: last " << (now - last) << " s ago (stale_timeout " << params_.stale_timeout << " s)";
    return refuse(why, s.str());
  };
  const bool vio = params_.mode == Params::Mode::Vio, ekf = params_.mode == Params::Mode::Ekf;
  if (vio) {  // before the IMU starts (disarmed): the start pose at rest
    if (!vio_) return refuse(why, "VIO not started (no start pose)");
    if (vio_->diverged()) return refuse(why, "VIO diverged: " + vio_->divergence());
  } else if (ekf && !have_pose_ && ekf_.initialized()) {  // from the start pose (startEkf)
    if (have_imu_ && now - first_imu_t_ > params_.stale_timeout) {
      std::ostringstream s;
      s.precision(3);
      s << "no pose yet: the IMU alone for " << (now - first_imu_t_) << " s (stale_timeout " << params_.stale_timeout
        << " s)";
      return refuse(why, s.str());
    }
  } else {
    if (!have_pose_) return refuse(why, have_imu_ ? "no pose yet (IMU only)" : "no input yet");
    if (now - last_pose_t_ > params_.stale_timeout) return stale("pose", last_pose_t_);
  }
  if (have_imu_ && now - last_imu_t_ > params_.stale_timeout) return stale("IMU", last_imu_t_);
  if (ekf && !ekf_.initialized()) return refuse(why, "EKF not initialised");
  const Eigen::Vector3d g(0, 0, -params_.ekf.gravity);
  VehicleState v;
  if (vio) {
    v.t = vio_->time();
    v.p = vio_->position();
    v.v = vio_->velocity();
    v.q = vio_->orientation();
    v.w = have_imu_ ? vio_->bodyRate() : Eigen::Vector3d::Zero();
    v.a = have_imu_ ? Eigen::Vector3d(v.q * (accel_ - vio_->accelBias()) + g) : Eigen::Vector3d::Zero();
  } else if (ekf) {
    const ImuPoseEkf::State& e = ekf_.current();
    v.t = e.t;
    v.p = e.p;
    v.v = e.v;
    v.q = e.q;
    v.w = e.has_imu ? Eigen::Vector3d(e.w - e.bg) : Eigen::Vector3d::Zero();
    v.a = e.has_imu ? Eigen::Vector3d(e.q * (e.f - e.ba) + g) : Eigen::Vector3d::Zero();
  } else {
    // The pose carried to the newest input's time: the IMU may lead the pose (a step in lockstep order, a few
    // in realtime, where tf and the IMU arrive apart): moved by the velocity, turned by the gyro.
    v.t = std::max(last_pose_t_, have_imu_ ? last_imu_t_ : last_pose_t_);
    const double lead = v.t - last_pose_t_;
    v.p = p_ + v_ * lead;
    v.v = v_;
    v.q = have_imu_ ? turned(q_, gyro_, lead) : q_;
    v.w = have_imu_ ? gyro_ : Eigen::Vector3d::Zero();
    v.a = have_imu_ ? Eigen::Vector3d(v.q * accel_ + g) : Eigen::Vector3d::Zero();
  }
  if (!isValid(v)) return refuse(why, "state not finite");
  if (why) why->clear();
  *out = v;
  return true;
}

std::string StateEstimator::reason() const {
  VehicleState v;
  std::string why;
  state(latestInput(), &v, &why);
  return why;
}

StateEstimator::Mat6 StateEstimator::poseCovariance() const {
  Mat6 c = Mat6::Zero();
  if ((params_.mode == Params::Mode::Ekf && ekf_.initialized()) || vio_) {
    const Eigen::Matrix<double, 15, 15> P = covariance();
    c << P.block<3, 3>(0, 0), P.block<3, 3>(0, 6), P.block<3, 3>(6, 0), P.block<3, 3>(6, 6);
  } else {
    c.topLeftCorner<3, 3>().diagonal().setConstant(params_.position_std * params_.position_std);
    c.bottomRightCorner<3, 3>().diagonal().setConstant(params_.attitude_std * params_.attitude_std);
  }
  return c;
}

StateEstimator::Mat6 StateEstimator::twistCovariance() const {
  Mat6 c = Mat6::Zero();
  if ((params_.mode == Params::Mode::Ekf && ekf_.initialized()) || vio_) {
    const Eigen::Matrix<double, 15, 15> P = covariance();
    c.topLeftCorner<3, 3>() = P.block<3, 3>(3, 3);
    // body rate = gyro - bias: gyro noise + bias uncertainty
    c.bottomRightCorner<3, 3>() = P.block<3, 3>(12, 12);
    c.bottomRightCorner<3, 3>().diagonal().array() += params_.ekf.gyro_variance;
  } else {
    c.topLeftCorner<3, 3>().diagonal().setConstant(params_.velocity_std * params_.velocity_std);
    c.bottomRightCorner<3, 3>().diagonal().setConstant(params_.rate_std * params_.rate_std);
  }
  return c;
}

Eigen::Matrix<double, 15, 15> StateEstimator::covariance() const {
  if (params_.mode == Params::Mode::Ekf && ekf_.initialized()) return ekf_.current().P;
  if (vio_) return vio_->droneCovariance();
  return Eigen::Matrix<double, 15, 15>::Zero();
}

}  // namespace dr
