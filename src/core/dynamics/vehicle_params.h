// FlightGoggles v2 vehicle parameters (AlphaPilot 2019), loaded from config/vehicle/flightgoggles.yaml.
#pragma once
#include <Eigen/Dense>

#include "common/config.h"

namespace dr {

struct VehicleParams {
  double mass;                   // kg
  Eigen::Vector3d inertia;       // kg m^2, diagonal
  double moment_arm;             // m, each rotor's lever on roll and on pitch (as FlightGoggles)
  double motor_time_constant;    // s
  double thrust_coefficient;     // N / (rad/s)^2
  double torque_coefficient;     // N m / (rad/s)^2
  double max_prop_speed;         // rad/s
  double drag_coefficient;       // 1/m, a_drag = -c |v| v
  double angular_process_noise;  // (rad/s)^2 per s
  double linear_process_noise;   // (m/s)^2 per s
  double min_arming_thrust;      // N
  double reset_timeout;          // s
  double gravity;                // m/s^2
  double collider_radius;        // m
  double rate_input_max;  // rad/s per axis: commanded rates are clamped here (sim/command_gate.h)

  double dt;  // s, fixed integration step (1/960)
  enum class Integrator { Euler, RK4 } integrator;
  bool process_noise;
  bool imu_noise = true;  // IMU white noise (tests switch it off)

  double lpf_gain_p, lpf_gain_q;  // 1/s^2, 1/s
  Eigen::Vector3d kp, ki, kd, integral_bound;

  double accel_variance, gyro_variance;  // IMU white noise, (m/s^2)^2, (rad/s)^2

  static VehicleParams fromYaml(const YamlFile& file);  // config/vehicle/flightgoggles.yaml
  double hoverThrust() const { return mass * gravity; }
  double maxThrust() const { return 4.0 * thrust_coefficient * max_prop_speed * max_prop_speed; }
  double hoverPropSpeed() const;  // rad/s per rotor
};

}  // namespace dr
