// Rotation helpers: the skew matrix, the exponential and logarithm maps of unit quaternions (rotation vectors in
// rad), an attitude turned by a body rate, the rotation about z by a yaw (rad).
#pragma once
#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace dr {

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  return (Eigen::Matrix3d() << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0).finished();
}
inline Eigen::Quaterniond expq(const Eigen::Vector3d& r) {
  const double a = r.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * r.x(), 0.5 * r.y(), 0.5 * r.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, r / a));
}
// q turned over dt by the body rate w (rad/s, body axes), w held; q itself for dt = 0.
inline Eigen::Quaterniond turned(const Eigen::Quaterniond& q, const Eigen::Vector3d& w, double dt) {
  return dt == 0.0 ? q : (q * expq(w * dt)).normalized();
}
inline Eigen::Matrix3d rotZ(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }
inline Eigen::Vector3d logq(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q.w() < 0 ? Eigen::Quaterniond(-q.coeffs()) : q);
  return aa.angle() * aa.axis();
}

}  // namespace dr
