#include "control/geometric.h"

#include "control/flatness.h"

namespace dr {

GeometricParams GeometricParams::fromYaml(const YamlFile& y) {
  GeometricParams p;
  p.kp = readGains(y, "kp");
  p.kv = readGains(y, "kv");
  p.k_r = readGains(y, "k_r");
  p.feedforward = y.getBool("feedforward");
  p.drag_feedforward = y.getBool("drag_feedforward");
  p.inner_loop_boost = y.getDouble("inner_loop_boost", 1.0, 10.0);
  return p;
}

RateThrustCommand GeometricController::compute(const VehicleState& s, const FlatReference& ref) {
  if (!isValid(s) || !isValid(ref)) return hoverCommand(limits_, s.t);
  const double m = limits_.mass;
  Eigen::Vector3d a_ff = ref.a, j_ff = ref.j;
  if (params_.drag_feedforward) {
    a_ff += dragCompensation(limits_.drag_coefficient, ref.v);
    j_ff += dragCompensationRate(limits_.drag_coefficient, ref.v, ref.a);
  }
  // thesis 4.26: F_des = m (r_ddot_T + Kp e_p + Kv e_v) + m g z_W. The thesis prints "- m g z_W", a typo (with
  // z up it asks for thrust along gravity): at hover F_des = m g z_W.
  Eigen::Vector3d F = m * (a_ff + params_.kp.cwiseProduct(ref.p - s.p) + params_.kv.cwiseProduct(ref.v - s.v) +
                           Eigen::Vector3d(0, 0, limits_.gravity));
  F = limitTilt(F, limits_);
  const double F_norm = F.norm();
  // Saturation keeps the direction of F (the attitude) and gives up magnitude.
  const Eigen::Vector3d z_des = F_norm > 1e-9 ? Eigen::Vector3d(F / F_norm) : Eigen::Vector3d::UnitZ();

  const Eigen::Matrix3d R = s.q.normalized().toRotationMatrix();
  const double u1 = F.dot(R.col(2));                                // thesis 4.27
  const Eigen::Matrix3d R_des = attitudeFromThrustAxis(z_des, ref.yaw);  // thesis 4.28-4.31
  const Eigen::Vector3d e_R = 0.5 * vee(R_des.transpose() * R - R.transpose() * R_des);  // 4.32

  Eigen::Vector3d w_ff = Eigen::Vector3d::Zero();
  if (params_.feedforward)
    w_ff = flatBodyRates(R_des, clampThrust(F_norm, limits_) / m, j_ff, ref.yaw_rate);
  // thesis 4.38: omega_c = omega_T - K_R e_R, omega_T in the body frame (R^T R_des: identity at zero error).
  Eigen::Vector3d rates = R.transpose() * R_des * w_ff - params_.k_r.cwiseProduct(e_R);
  rates = boostRateCommand(rates, s.w, params_.inner_loop_boost);

  debug_ = {R_des};
  return applyLimits({s.t, rates, u1}, limits_);
}

}  // namespace dr
