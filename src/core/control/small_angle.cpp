#include "control/small_angle.h"

#include <algorithm>
#include <cmath>

#include "control/flatness.h"

namespace dr {

SmallAngleParams SmallAngleParams::fromYaml(const YamlFile& y) {
  SmallAngleParams p;
  p.kp = readGains(y, "kp");
  p.kd = readGains(y, "kd");
  p.k_attitude = readGains(y, "k_attitude");
  p.max_tilt = y.getDouble("max_tilt_deg", 1.0, 89.0) * M_PI / 180.0;
  p.feedforward = y.getBool("feedforward");
  p.drag_feedforward = y.getBool("drag_feedforward");
  p.inner_loop_boost = y.getDouble("inner_loop_boost", 1.0, 10.0);
  return p;
}

Eigen::Vector3d smallAngleInversion(const Eigen::Vector3d& a, double yaw, double mass, double g) {
  const double s = std::sin(yaw), c = std::cos(yaw);
  return Eigen::Vector3d(mass * (g + a.z()),         // thesis 4.19: u1 = m (g + a_z)
                         (a.x() * s - a.y() * c) / g,  // thesis 4.20: phi_des
                         (a.x() * c + a.y() * s) / g); // thesis 4.21: theta_des
}

Eigen::Vector3d eulerZYX(const Eigen::Matrix3d& R) {
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
                         std::atan2(R(1, 0), R(0, 0)));
}

RateThrustCommand SmallAngleController::compute(const VehicleState& s, const FlatReference& ref) {
  if (!isValid(s) || !isValid(ref)) return hoverCommand(limits_, s.t);
  const double m = limits_.mass, g = limits_.gravity;
  Eigen::Vector3d a_ff = ref.a, j_ff = ref.j;
  if (params_.drag_feedforward) {
    a_ff += dragCompensation(limits_.drag_coefficient, ref.v);
    j_ff += dragCompensationRate(limits_.drag_coefficient, ref.v, ref.a);
  }
  // thesis 4.16-4.18: commanded acceleration r_ddot_des = r_ddot_T + Kd e_v + Kp e_p
  const Eigen::Vector3d a_cmd = a_ff + params_.kd.cwiseProduct(ref.v - s.v) + params_.kp.cwiseProduct(ref.p - s.p);
  const Eigen::Vector3d u = smallAngleInversion(a_cmd, ref.yaw, m, g);
  Eigen::Vector2d tilt_des(u[1], u[2]);
  const double max_tilt = std::min(params_.max_tilt, limits_.max_tilt);
  if (tilt_des.norm() > max_tilt) tilt_des *= max_tilt / tilt_des.norm();

  const Eigen::Vector3d euler = eulerZYX(s.q.toRotationMatrix());
  // thesis 4.35-4.37: attitude error -> body rates (p ~ roll rate, q ~ pitch rate near hover)
  Eigen::Vector3d rates(params_.k_attitude[0] * (tilt_des[0] - euler[0]),
                        params_.k_attitude[1] * (tilt_des[1] - euler[1]),
                        params_.k_attitude[2] * wrapAngle(ref.yaw - euler[2]));
  if (params_.feedforward) {
    // Derivative of 4.20-4.21 along the reference (jerk, yaw rate): linearised flatness.
    const double sy = std::sin(ref.yaw), cy = std::cos(ref.yaw), wz = ref.yaw_rate;
    rates[0] += (j_ff.x() * sy - j_ff.y() * cy + wz * (a_ff.x() * cy + a_ff.y() * sy)) / g;
    rates[1] += (j_ff.x() * cy + j_ff.y() * sy + wz * (a_ff.y() * cy - a_ff.x() * sy)) / g;
    rates[2] += wz;
  }
  return applyLimits({s.t, boostRateCommand(rates, s.w, params_.inner_loop_boost), u[0]}, limits_);
}

}  // namespace dr
