#include "control/failsafe.h"

#include <algorithm>
#include <cmath>

namespace dr {

FailSafeParams FailSafeParams::fromYaml(const YamlFile& controller) {
  FailSafeParams p;
  const YamlFile f = controller.child("failsafe");
  p.hover_time = f.getDouble("hover_time", 0.0, 60.0);
  p.descent_speed = f.getDouble("descent_speed", 0.05, 5.0);
  p.land_height = f.getDouble("land_height", 0.0, 10.0);
  p.level_gain = f.getDouble("level_gain", 0.1, 50.0);
  p.vertical_gain = f.getDouble("vertical_gain", 0.1, 50.0);
  return p;
}

RateThrustCommand FailSafe::blind(double t, const VehicleState& last) {
  if (!blind_) {
    blind_ = true;
    t_start_ = t;
    pred_ = last;
    pred_.t = std::min(last.t, t);
    last_cmd_ = hoverCommand(limits_, t);
    last_cmd_.rates = last.w;
  }
  // Predict from the previous command to t (small steps: the gap may be several control periods).
  const Eigen::Vector3d g(0, 0, limits_.gravity);
  while (pred_.t < t - 1e-12) {
    const double dt = std::min(t - pred_.t, 1.0 / 240.0);
    const Eigen::Vector3d w = last_cmd_.rates * dt;
    if (w.norm() > 0) pred_.q = (pred_.q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized()))).normalized();
    const Eigen::Vector3d acc = pred_.q * Eigen::Vector3d(0, 0, last_cmd_.thrust / limits_.mass) - g;
    pred_.p += pred_.v * dt + 0.5 * acc * dt * dt;
    pred_.v += acc * dt;
    pred_.w = last_cmd_.rates;
    pred_.t += dt;
  }
  // Level: rotate body z onto world up (rates in body), no yaw rate.
  const Eigen::Vector3d up_body = pred_.q.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(up_body);
  const double angle = std::atan2(axis.norm(), up_body.z());
  Eigen::Vector3d rates = Eigen::Vector3d::Zero();
  if (axis.norm() > 1e-9) rates = p_.level_gain * angle * axis.normalized();
  rates.z() = 0.0;
  // Vertical: cancel the predicted vertical velocity, then descend; on the ground, minimum thrust.
  RateThrustCommand c;
  c.t = t;
  c.rates = clampRates(rates, limits_);
  if (pred_.p.z() <= p_.land_height && t - t_start_ >= p_.hover_time) {
    c.thrust = limits_.min_thrust;
  } else {
    // Above land_height here once the hover is over: hover, then descend.
    const double vz_target = t - t_start_ < p_.hover_time ? 0.0 : -p_.descent_speed;
    const double az = -p_.vertical_gain * (pred_.v.z() - vz_target);
    c.thrust = clampThrust(limits_.mass * (limits_.gravity + az) / std::max(0.5, up_body.z()), limits_);
  }
  last_cmd_ = c;
  return c;
}

FlatReference FailSafe::hold(double t, const VehicleState& s) {
  if (!hold_) {
    hold_ = true;
    t_hold_ = t;
    hold_ref_ = holdReference(s);
  }
  FlatReference r = hold_ref_;
  r.t = t;
  const double descent = t - t_hold_ - p_.hover_time;
  if (descent > 0) {
    const double top = hold_ref_.p.z();
    r.p.z() = std::max(std::min(top, p_.land_height), top - p_.descent_speed * descent);
    if (r.p.z() > std::min(top, p_.land_height)) r.v.z() = -p_.descent_speed;
  }
  return r;
}

}  // namespace dr
