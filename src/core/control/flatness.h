// Differential flatness (thesis section 3.2): feed-forward body rates of a reference, and the drag feed-forward.
#pragma once
#include <Eigen/Dense>

namespace dr {

// Body rates (rad/s, in the frame R) of a vehicle with attitude R and collective thrust per mass thrust_per_mass
// (m/s^2, > 0) following jerk j (m/s^3) and yaw rate:
//   h_omega = m/u1 (j - (z_B . j) z_B),  p = -h_omega . y_B,  q = h_omega . x_B,  r = yaw_rate z_W . z_B.
Eigen::Vector3d flatBodyRates(const Eigen::Matrix3d& R, double thrust_per_mass,
                              const Eigen::Vector3d& jerk, double yaw_rate);

// Acceleration that cancels the drag -c |v| v at velocity v: + c |v| v.
Eigen::Vector3d dragCompensation(double c, const Eigen::Vector3d& v);
// Its time derivative at acceleration a: c (|v| a + (v . a) / |v| v) (jerk feed-forward).
Eigen::Vector3d dragCompensationRate(double c, const Eigen::Vector3d& v, const Eigen::Vector3d& a);

// Desired attitude from the thrust axis z_B,des (unit) and yaw (thesis 4.28-4.31):
// x_C = (cos yaw, sin yaw, 0), y_B = z_B x x_C / |.|, x_B = y_B x z_B.
// Near the singularity (z_B parallel to x_C) y_C = (-sin yaw, cos yaw, 0) is used instead.
Eigen::Matrix3d attitudeFromThrustAxis(const Eigen::Vector3d& z_b, double yaw);

// vee map of a skew matrix: [0 -c b; c 0 -a; -b a 0] -> (a, b, c).
inline Eigen::Vector3d vee(const Eigen::Matrix3d& S) { return Eigen::Vector3d(S(2, 1), S(0, 2), S(1, 0)); }

}  // namespace dr
