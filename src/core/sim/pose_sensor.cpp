#include "sim/pose_sensor.h"

#include <cmath>
#include <stdexcept>

namespace dr {

PoseSensor::Params PoseSensor::Params::fromYaml(const YamlFile& y) {
  Params p;
  p.rate = y.getDouble("rate", 0.1, 10000.0);
  p.position_std = y.getDouble("position_std", 0.0, 10.0);
  p.attitude_std = y.getDouble("attitude_std_deg", 0.0, 90.0) * M_PI / 180.0;
  p.latency = y.getDouble("latency", 0.0, 1.0);
  return p;
}

PoseSensor::PoseSensor(const Params& params, uint64_t seed) : params_(params), rng_(seed) {
  if (!(params.rate > 0) || !(params.position_std >= 0) || !(params.attitude_std >= 0) || !(params.latency >= 0))
    throw std::invalid_argument("PoseSensor: rate must be > 0, noise and latency >= 0");
}

void PoseSensor::push(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  const double period = 1.0 / params_.rate;
  if (t + 1e-9 < next_sample_) return;
  // Keep the sample grid (no drift), but do not burst after a gap.
  next_sample_ = (next_sample_ < -1e299 || t - next_sample_ > period) ? t + period : next_sample_ + period;
  PoseMeasurement m;
  m.t = t;
  const Eigen::Vector3d dp(normal_(rng_), normal_(rng_), normal_(rng_));
  const Eigen::Vector3d dth(normal_(rng_), normal_(rng_), normal_(rng_));
  m.p = p + params_.position_std * dp;
  const Eigen::Vector3d r = params_.attitude_std * dth;
  const double a = r.norm();
  const Eigen::Quaterniond dq = a > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(a, r / a)) : Eigen::Quaterniond::Identity();
  m.q = (q.normalized() * dq).normalized();  // error in the body frame
  m.covariance.topLeftCorner<3, 3>().diagonal().setConstant(params_.position_std * params_.position_std);
  m.covariance.bottomRightCorner<3, 3>().diagonal().setConstant(params_.attitude_std * params_.attitude_std);
  pending_.push_back(m);
}

std::vector<PoseMeasurement> PoseSensor::poll(double now) {
  std::vector<PoseMeasurement> out;
  while (!pending_.empty() && pending_.front().t + params_.latency <= now + 1e-9) {
    out.push_back(pending_.front());
    pending_.pop_front();
  }
  return out;
}

}  // namespace dr
