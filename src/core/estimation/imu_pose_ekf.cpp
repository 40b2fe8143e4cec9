#include "estimation/imu_pose_ekf.h"

#include <cmath>
#include <stdexcept>

namespace dr {

ImuPoseEkf::ImuPoseEkf(const Params& params) : params_(params) {
  if (!(params.buffer_duration >= 0) || !(params.max_imu_dt > 0) || !(params.gravity > 0))
    throw std::invalid_argument("ImuPoseEkf: buffer_duration >= 0, max_imu_dt > 0, gravity > 0 required");
}

void ImuPoseEkf::propagate(const State& s, double t_next, State* o) const {
  const double dt = t_next - s.t;
  *o = s;
  o->t = t_next;
  if (!s.has_imu || dt <= 0) return;  // no sample yet: hold (vehicle at rest before arming)
  const ImuNoise n{params_.accel_variance, params_.gyro_variance, params_.linear_process_noise,
                   params_.accel_bias_walk, params_.gyro_bias_walk};
  const ImuStep st = imuStep(s.p, s.v, s.q, s.ba, s.bg, s.f, s.w, dt, params_.gravity, n);
  o->p = st.p;
  o->v = st.v;
  o->q = st.q;
  o->P = st.F * s.P * st.F.transpose() + st.Q;
}

bool ImuPoseEkf::onImu(double t, const Eigen::Vector3d& f, const Eigen::Vector3d& w, std::string* why) {
  if (!std::isfinite(t) || !f.allFinite() || !w.allFinite()) return refuse(why, "IMU sample not finite");
  if (f.norm() > kMaxSpecificForce || w.norm() > kMaxBodyRate)
    return refuse(why, "IMU sample beyond the sensor's range");
  if (!initialized()) return refuse(why, "no pose yet");
  const State& last = buffer_.back();
  if (!finite(last)) {  // cannot happen through the gates below; recover all the same
    reset();
    return refuse(why, "state was not finite: re-initialising from the next pose");
  }
  // At rest (the start pose, or a pose before the IMU) stamped on another clock than the IMU: its first sample
  // starts the filter's time.
  if (!last.has_imu && t <= last.t) buffer_.back().t = t;
  else if (t <= last.t) return refuse(why, "IMU sample not newer than the state");
  State next;
  if (last.has_imu && t - last.t > params_.max_imu_dt) {
    next = last;  // gap: do not integrate a stale sample over it; the covariance grows below
    next.t = t;
    next.P.block<3, 3>(3, 3).diagonal().array() += params_.linear_process_noise * (t - last.t);
  } else {
    propagate(last, t, &next);
  }
  if (!finite(next)) return refuse(why, "IMU sample makes the state non-finite");
  next.f = f;
  next.w = w;
  next.has_imu = true;
  buffer_.push_back(next);
  while (buffer_.size() > 2 && buffer_.back().t - buffer_[1].t > params_.buffer_duration) buffer_.pop_front();
  return true;
}

bool ImuPoseEkf::finite(const State& s) {
  return std::isfinite(s.t) && s.p.allFinite() && s.v.allFinite() && s.q.coeffs().allFinite() && s.ba.allFinite() &&
         s.bg.allFinite() && s.P.allFinite();
}

double ImuPoseEkf::correct(State* s, const Eigen::Vector3d& zp, const Eigen::Quaterniond& zq, const Mat6& R,
                           double max_nis) const {
  Eigen::Matrix<double, 6, 1> r;
  r << zp - s->p, logq(s->q.conjugate() * zq);
  Eigen::Matrix<double, 6, 15> H = Eigen::Matrix<double, 6, 15>::Zero();
  H.block<3, 3>(0, 0).setIdentity();
  H.block<3, 3>(3, 6).setIdentity();
  const Mat6 S = H * s->P * H.transpose() + R;
  const Mat6 S_inv = S.ldlt().solve(Mat6::Identity());
  const double nis = r.dot(S_inv * r);
  if (!(nis <= max_nis)) return nis;  // NaN fails too
  const Eigen::Matrix<double, 15, 6> K = s->P * H.transpose() * S_inv;
  const Eigen::Matrix<double, 15, 1> dx = K * r;
  s->p += dx.segment<3>(0);
  s->v += dx.segment<3>(3);
  s->q = (s->q * expq(dx.segment<3>(6))).normalized();
  s->ba += dx.segment<3>(9);
  s->bg += dx.segment<3>(12);
  const Mat15 IKH = Mat15::Identity() - K * H;
  s->P = IKH * s->P * IKH.transpose() + K * R * K.transpose();  // Joseph form
  s->P = 0.5 * (s->P + s->P.transpose());
  return nis;
}

void ImuPoseEkf::setStart(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (!std::isfinite(t) || !p.allFinite() || !q.coeffs().allFinite() || q.norm() < 0.5)
    throw std::invalid_argument("ImuPoseEkf: start pose not finite");
  have_start_ = true;
  start_p_ = p;
  start_q_ = q.normalized();
  if (!initialized()) buffer_.assign(1, atRest(t, p, start_q_, Mat6::Zero()));
}

ImuPoseEkf::State ImuPoseEkf::atRest(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                                     const Mat6& R) const {
  State s;
  s.t = t;
  s.p = have_start_ ? start_p_ : p;
  s.q = have_start_ ? start_q_ : q;
  s.P.block<3, 3>(0, 0) = have_start_ ? Eigen::Matrix3d::Identity() * std::pow(params_.start_position_std, 2)
                                      : Eigen::Matrix3d(R.block<3, 3>(0, 0));
  s.P.block<3, 3>(6, 6) = have_start_ ? Eigen::Matrix3d::Identity() * std::pow(params_.start_attitude_std, 2)
                                      : Eigen::Matrix3d(R.block<3, 3>(3, 3));
  s.P.block<3, 3>(3, 3).diagonal().setConstant(std::pow(params_.init_velocity_std, 2));
  s.P.block<3, 3>(9, 9).diagonal().setConstant(std::pow(params_.init_accel_bias_std, 2));
  s.P.block<3, 3>(12, 12).diagonal().setConstant(std::pow(params_.init_gyro_bias_std, 2));
  return s;
}

bool ImuPoseEkf::onPose(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q, const Mat6& R,
                        std::string* why) {
  if (!std::isfinite(t) || !p.allFinite() || !q.coeffs().allFinite() || q.norm() < 0.5 || !R.allFinite())
    return refuse(why, "pose not finite");
  const Eigen::Quaterniond qn = q.normalized();
  if (!initialized() || !buffer_.back().has_imu) {
    // Before the first IMU sample (FlightGoggles sends IMU only once armed, at rest): take the pose, or the known
    // start pose.
    buffer_.assign(1, atRest(initialized() ? std::max(t, buffer_.back().t) : t, p, qn, R));
    return true;
  }
  size_t i = buffer_.size() - 1;
  if (params_.compensate_latency) {
    if (t < buffer_.front().t - 1e-9) return refuse(why, "pose older than the IMU buffer");
    // The buffered state nearest in time at or before t (IMU at 960 Hz: within one step).
    while (i > 0 && buffer_[i].t > t + 1e-9) --i;
    if (i + 1 < buffer_.size() && buffer_[i + 1].t - t < t - buffer_[i].t) ++i;
  }
  State corrected = buffer_[i];
  const double nis = correct(&corrected, p, qn, R, params_.pose_gate_chi2);
  if (!(nis <= params_.pose_gate_chi2) || !finite(corrected)) {
    ++gated_poses_;
    if (++consecutive_gated_ >= params_.pose_gate_resets) {  // every pose disagrees: the filter diverged
      ++resets_;
      consecutive_gated_ = 0;
      reset();
      return onPose(t, p, qn, R, why);
    }
    return refuse(why, "pose rejected by the Mahalanobis gate");
  }
  consecutive_gated_ = 0;
  buffer_[i] = corrected;
  repropagate(&buffer_, i, [this](const State& s, double t1, State* o) { propagate(s, t1, o); });  // to now
  return true;
}

}  // namespace dr
