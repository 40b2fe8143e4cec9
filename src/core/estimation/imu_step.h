// One IMU step of the error-state filters' nominal state and first-order error transition (shared by
// the pose EKF and the VIO filter), and the IMU readings a racing quadrotor can give.
#pragma once
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <utility>

#include "common/so3.h"
#include "common/types.h"

namespace dr {

// Physically possible IMU readings of a racing quadrotor (a reading beyond them is a fault, not data):
constexpr double kMaxSpecificForce = 1000.0;  // m/s^2 (~100 g; FlightGoggles' vehicle reaches ~4 g)
constexpr double kMaxBodyRate = 100.0;        // rad/s (FlightGoggles' rate limits are ~20 rad/s)

struct ImuNoise {
  double accel_variance = 0, gyro_variance = 0;  // white noise per sample
  double velocity_noise = 0;                     // (m/s)^2/s the accelerometer does not see
  double accel_bias_walk = 0, gyro_bias_walk = 0;  // per second
};

// Error state [dp dv dtheta dba dbg], attitude error in the body frame (q_true = q Exp(dtheta)).
struct ImuStep {
  Eigen::Vector3d p, v;
  Eigen::Quaterniond q;
  Eigen::Matrix<double, 15, 15> F, Q;  // error transition and discrete process noise over dt
};
// Integrates the sample (f, w) held over dt from (p, v, q) with the biases removed.
inline ImuStep imuStep(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Quaterniond& q,
                       const Eigen::Vector3d& ba, const Eigen::Vector3d& bg, const Eigen::Vector3d& f_meas,
                       const Eigen::Vector3d& w_meas, double dt, double gravity, const ImuNoise& n) {
  ImuStep o;
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Eigen::Vector3d f = f_meas - ba, w = w_meas - bg;
  const Eigen::Vector3d a = R * f - Eigen::Vector3d(0, 0, gravity);
  const Eigen::Quaterniond dq = expq(w * dt);
  o.p = p + v * dt + 0.5 * a * dt * dt;
  o.v = v + a * dt;
  o.q = (q * dq).normalized();
  o.F.setIdentity();
  o.F.block<3, 3>(0, 3) = Eigen::Matrix3d::Identity() * dt;
  o.F.block<3, 3>(3, 6) = -R * skew(f) * dt;
  o.F.block<3, 3>(3, 9) = -R * dt;
  o.F.block<3, 3>(6, 6) = dq.toRotationMatrix().transpose();
  o.F.block<3, 3>(6, 12) = -Eigen::Matrix3d::Identity() * dt;
  o.Q.setZero();
  o.Q.block<3, 3>(3, 3).diagonal().setConstant(n.accel_variance * dt * dt + n.velocity_noise * dt);
  o.Q.block<3, 3>(6, 6).diagonal().setConstant(n.gyro_variance * dt * dt);
  o.Q.block<3, 3>(9, 9).diagonal().setConstant(n.accel_bias_walk * dt);
  o.Q.block<3, 3>(12, 12).diagonal().setConstant(n.gyro_bias_walk * dt);
  return o;
}

// Propagates the states after buffer[from] again, each step with its own IMU sample (f, w, has_imu):
// propagate(state, t_next, &next) as the filter's.
template <class Buffer, class Propagate>
void repropagate(Buffer* buffer, size_t from, const Propagate& propagate) {
  for (size_t j = from + 1; j < buffer->size(); ++j) {
    typename Buffer::value_type next;
    propagate((*buffer)[j - 1], (*buffer)[j].t, &next);
    next.f = (*buffer)[j].f;
    next.w = (*buffer)[j].w;
    next.has_imu = (*buffer)[j].has_imu;
    (*buffer)[j] = std::move(next);
  }
}

}  // namespace dr
