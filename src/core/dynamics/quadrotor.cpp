#include "dynamics/quadrotor.h"

#include <cmath>
#include <limits>

namespace dr {

Eigen::Matrix<double, 2, 4> Quadrotor::rotorLevers(double arm) {
  Eigen::Matrix<double, 2, 4> r;  // columns: front-left, back-left, back-right, front-right
  r << arm, arm, -arm, -arm,      // roll:  left rotors raise the left side
      -arm, arm, arm, -arm;       // pitch: back rotors pitch the nose down (+y torque)
  return r;
}

// FlightGoggles' yaw torque -w0^2 + w1^2 - w2^2 + w3^2: diagonal pairs spin alike.
Eigen::Vector4d Quadrotor::yawSigns() { return Eigen::Vector4d(-1, 1, -1, 1); }

Quadrotor::Quadrotor(const VehicleParams& params, uint64_t seed) : params_(params), rng_(seed) {
  mix_.topRows<2>() = params_.thrust_coefficient * rotorLevers(params_.moment_arm);
  mix_.row(2) = params_.torque_coefficient * yawSigns().transpose();
  mix_.row(3).setConstant(params_.thrust_coefficient);
  mix_inv_ = mix_.inverse();
  reset(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), 0.0);
}

void Quadrotor::reset(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, double t) {
  state_ = State();
  state_.p = p;
  state_.q = q.normalized();
  state_.rotor_speed.setConstant(params_.hoverPropSpeed());  // as FlightGoggles' reset
  rotor_cmd_ = state_.rotor_speed;
  lpf_x_ = lpf_xd_ = integral_ = accel_world_ = kick_ = Eigen::Vector3d::Zero();
  imu_ = ImuSample{t};
  cmd_ = RateThrustCommand();
  t_ = reset_t_ = t;
  armed_ = false;
  arm_time_ = std::numeric_limits<double>::quiet_NaN();
}

bool Quadrotor::setCommand(const RateThrustCommand& cmd) {
  if (!isValid(cmd)) return false;
  cmd_ = cmd;
  // As FlightGoggles: strictly after reset_timeout, thrust at or above min_arming_thrust.
  if (!armed_ && cmd.thrust >= params_.min_arming_thrust && t_ - reset_t_ > params_.reset_timeout + 1e-12) {
    armed_ = true;
    arm_time_ = t_;
  }
  return true;
}

void Quadrotor::setState(const State& s) {
  state_ = s;
  state_.q.normalize();
  kick_.setZero();
  accel_world_ = Eigen::Vector3d(derivative(state_).v);
}

void Quadrotor::updateInnerLoop() {
  const double dt = params_.dt;
  // 2nd-order low-pass x'' = gp (u - x) - gq x', backward Euler as FlightGoggles' LowPassFilter, fed
  // the gyro sample the IMU published at the previous step (noise and all), as FlightGoggles does.
  const double gp = params_.lpf_gain_p, gq = params_.lpf_gain_q;
  const double det = gp * dt * dt + gq * dt + 1.0;
  const Eigen::Vector3d u = imu_.gyro;
  const Eigen::Vector3d xd = (lpf_xd_ + gp * dt * (u - lpf_x_)) / det;
  lpf_x_ = (dt * (lpf_xd_ + gq * lpf_x_) + lpf_x_ + dt * dt * gp * u) / det;
  lpf_xd_ = xd;
  // Rate PID on the filtered rate: angular-acceleration command, derivative on the measurement.
  const Eigen::Vector3d err = cmd_.rates - lpf_x_;
  integral_ = (integral_ + dt * err).cwiseMax(-params_.integral_bound).cwiseMin(params_.integral_bound);
  const Eigen::Vector3d alpha =
      params_.kp.cwiseProduct(err) + params_.ki.cwiseProduct(integral_) - params_.kd.cwiseProduct(lpf_xd_);
  Eigen::Vector4d wrench;
  wrench << params_.inertia.cwiseProduct(alpha), cmd_.thrust;
  const Eigen::Vector4d w2 = mix_inv_ * wrench;
  for (int i = 0; i < 4; ++i) rotor_cmd_(i) = std::min(std::sqrt(std::max(w2(i), 0.0)), params_.max_prop_speed);
}

Quadrotor::Deriv Quadrotor::derivative(const State& s) const {
  Deriv d;
  const Eigen::Vector4d w2 = s.rotor_speed.cwiseProduct(s.rotor_speed);
  const Eigen::Vector4d wrench = mix_ * w2;  // torque x, y, z, thrust
  const Eigen::Matrix3d R = s.q.toRotationMatrix();
  d.p = s.v;
  d.v = R.col(2) * (wrench(3) / params_.mass) - Eigen::Vector3d(0, 0, params_.gravity) -
        params_.drag_coefficient * s.v.norm() * s.v + kick_;
  const Eigen::Quaterniond qd(0.0, s.w.x(), s.w.y(), s.w.z());
  d.q = 0.5 * (s.q * qd).coeffs();
  const Eigen::Vector3d Iw = params_.inertia.cwiseProduct(s.w);
  d.w = (wrench.head<3>() - s.w.cross(Iw)).cwiseQuotient(params_.inertia);
  d.rotor = (rotor_cmd_ - s.rotor_speed) / params_.motor_time_constant;
  return d;
}

Quadrotor::State Quadrotor::add(const State& s, const Deriv& d, double h) {
  State o;
  o.p = s.p + h * d.p;
  o.v = s.v + h * d.v;
  o.q.coeffs() = s.q.coeffs() + h * d.q;
  o.q.normalize();
  o.w = s.w + h * d.w;
  o.rotor_speed = s.rotor_speed + h * d.rotor;
  return o;
}

void Quadrotor::step() {
  const double dt = params_.dt;
  t_ += dt;
  if (!armed_) return;
  updateInnerLoop();
  if (params_.integrator == VehicleParams::Integrator::Euler) {
    state_ = add(state_, derivative(state_), dt);
  } else {
    const Deriv k1 = derivative(state_);
    const Deriv k2 = derivative(add(state_, k1, dt / 2));
    const Deriv k3 = derivative(add(state_, k2, dt / 2));
    const Deriv k4 = derivative(add(state_, k3, dt));
    Deriv k;
    k.p = (k1.p + 2 * k2.p + 2 * k3.p + k4.p) / 6;
    k.v = (k1.v + 2 * k2.v + 2 * k3.v + k4.v) / 6;
    k.q = (k1.q + 2 * k2.q + 2 * k3.q + k4.q) / 6;
    k.w = (k1.w + 2 * k2.w + 2 * k3.w + k4.w) / 6;
    k.rotor = (k1.rotor + 2 * k2.rotor + 2 * k3.rotor + k4.rotor) / 6;
    state_ = add(state_, k, dt);
  }
  Eigen::Vector3d kick = Eigen::Vector3d::Zero();
  if (params_.process_noise) {
    // White accelerations of variance q/dt per step (q per second), as FlightGoggles: the angular one enters
    // the rate at once, the linear one (the kick) acts over the next step (quadrotor.h).
    const double sa = std::sqrt(params_.angular_process_noise * dt);
    for (int i = 0; i < 3; ++i) state_.w(i) += sa * normal_(rng_);
    const double sl = std::sqrt(params_.linear_process_noise / dt);
    for (int i = 0; i < 3; ++i) kick(i) = sl * normal_(rng_);
  }
  accel_world_ = derivative(state_).v - kick_;  // without the kick that acted over this step
  kick_ = kick;
  imu_.t = t_;
  imu_.accel = specificForceBody();
  imu_.gyro = state_.w;
  if (params_.imu_noise) {
    const double sf = std::sqrt(params_.accel_variance), sg = std::sqrt(params_.gyro_variance);
    for (int i = 0; i < 3; ++i) imu_.accel(i) += sf * normal_(rng_);
    for (int i = 0; i < 3; ++i) imu_.gyro(i) += sg * normal_(rng_);
  }
}

Eigen::Vector3d Quadrotor::specificForceBody() const {
  const Eigen::Vector3d a = armed_ ? Eigen::Vector3d(accel_world_ + kick_) : Eigen::Vector3d::Zero();
  return state_.q.conjugate() * (a + Eigen::Vector3d(0, 0, params_.gravity));
}

VehicleState Quadrotor::vehicleState() const {
  const Eigen::Vector3d a = armed_ ? accel_world_ : Eigen::Vector3d::Zero();  // without the process-noise kick
  return {t_, state_.p, state_.v, state_.q, state_.w, a};
}

}  // namespace dr
