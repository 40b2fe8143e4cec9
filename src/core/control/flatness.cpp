#include "control/flatness.h"

#include <algorithm>
#include <cmath>

namespace dr {

Eigen::Vector3d flatBodyRates(const Eigen::Matrix3d& R, double thrust_per_mass,
                              const Eigen::Vector3d& jerk, double yaw_rate) {
  const Eigen::Vector3d x_b = R.col(0), y_b = R.col(1), z_b = R.col(2);
  const double f = std::max(thrust_per_mass, 1e-3);
  const Eigen::Vector3d h = (jerk - z_b.dot(jerk) * z_b) / f;  // thesis 3.2: h_omega
  return Eigen::Vector3d(-h.dot(y_b), h.dot(x_b), yaw_rate * z_b.z());
}

Eigen::Vector3d dragCompensation(double c, const Eigen::Vector3d& v) { return c * v.norm() * v; }

Eigen::Vector3d dragCompensationRate(double c, const Eigen::Vector3d& v, const Eigen::Vector3d& a) {
  const double s = v.norm();
  if (s < 1e-9) return Eigen::Vector3d::Zero();
  return c * (s * a + v.dot(a) / s * v);
}

Eigen::Matrix3d attitudeFromThrustAxis(const Eigen::Vector3d& z_b, double yaw) {
  const Eigen::Vector3d x_c(std::cos(yaw), std::sin(yaw), 0.0);
  Eigen::Vector3d y_b = z_b.cross(x_c);  // thesis 4.29
  if (y_b.norm() < 1e-6) {               // thrust axis along the heading: use y_C instead
    const Eigen::Vector3d y_c(-std::sin(yaw), std::cos(yaw), 0.0);
    const Eigen::Vector3d x_b = y_c.cross(z_b).normalized();
    y_b = z_b.cross(x_b);
  }
  y_b.normalize();
  Eigen::Matrix3d R;
  R.col(0) = y_b.cross(z_b);  // thesis 4.30
  R.col(1) = y_b;
  R.col(2) = z_b;             // thesis 4.28
  return R;                   // thesis 4.31: R_des = [x_B y_B z_B]
}

}  // namespace dr
