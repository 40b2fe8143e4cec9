// FlightGoggles v2 quadrotor (AlphaPilot 2019) as its flightgoggles_uav_dynamics node: rigid body, X-frame mixer
// (each rotor's lever on roll and pitch is moment_arm; rotors FL, BL, BR, FR spin -,+,-,+ in yaw), first-order
// motors, quadratic drag, rate PID inner loop on the low-passed gyro sample of the previous step, process noise,
// IMU (the specific force includes the linear process-noise kick, which then acts over the next step), arming.
// Fixed step params.dt. Frames: world z up; body x forward, y left, z up; q maps body to world.
#pragma once
#include <cstdint>
#include <random>

#include "common/types.h"
#include "dynamics/vehicle_params.h"

namespace dr {

struct ImuSample {
  double t = 0;
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // specific force, body, m/s^2
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // body rates, rad/s
};

class Quadrotor {
 public:
  struct State {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m, world
    Eigen::Vector3d v = Eigen::Vector3d::Zero();  // m/s, world
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    Eigen::Vector3d w = Eigen::Vector3d::Zero();            // rad/s, body
    Eigen::Vector4d rotor_speed = Eigen::Vector4d::Zero();  // rad/s; rotors FL, BL, BR, FR
  };

  Quadrotor(const VehicleParams& params, uint64_t seed);

  // At rest at (p, q), rotors at hover speed, disarmed, filter and integrator cleared.
  void reset(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, double t = 0);
  // Returns false (and ignores the command) if it is not finite or thrust < 0. The first valid
  // command with thrust >= min_arming_thrust at least reset_timeout after reset() arms the vehicle.
  bool setCommand(const RateThrustCommand& cmd);
  void step();  // one step of params.dt; the vehicle does not move before arming

  const State& state() const { return state_; }
  double time() const { return t_; }
  bool armed() const { return armed_; }
  double armTime() const { return arm_time_; }  // NaN until armed
  Eigen::Vector3d specificForceBody() const;    // accelerometer reading without its white noise (body)
  // The IMU sample of the last step (zero before arming): what the bridge publishes and the rate
  // loop's filter reads at the next step. White noise per params accel/gyro_variance and imu_noise.
  const ImuSample& imu() const { return imu_; }
  VehicleState vehicleState() const;            // t, p, v, q, w, a (world)
  const VehicleParams& params() const { return params_; }

  // Inner-loop internals (tests, diagnostics).
  const Eigen::Vector3d& filteredRate() const { return lpf_x_; }
  const Eigen::Vector4d& rotorSpeedCommand() const { return rotor_cmd_; }
  const RateThrustCommand& command() const { return cmd_; }
  // Overwrite the physical state (tests and tools; does not change arming).
  void setState(const State& s);
  // Roll and pitch levers (body y and -x, m; each moment_arm itself) and yaw-torque signs of rotors FL, BL, BR, FR.
  static Eigen::Matrix<double, 2, 4> rotorLevers(double arm);
  static Eigen::Vector4d yawSigns();

 private:
  struct Deriv {
    Eigen::Vector3d p, v;
    Eigen::Vector4d q;
    Eigen::Vector3d w;
    Eigen::Vector4d rotor;
  };
  void updateInnerLoop();
  Deriv derivative(const State& s) const;
  static State add(const State& s, const Deriv& d, double h);

  VehicleParams params_;
  State state_;
  Eigen::Matrix4d mix_;      // rotor speed^2 -> (torque x, y, z, thrust)
  Eigen::Matrix4d mix_inv_;  // (torque, thrust) -> rotor speed^2
  Eigen::Vector3d lpf_x_ = Eigen::Vector3d::Zero(), lpf_xd_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector4d rotor_cmd_ = Eigen::Vector4d::Zero();
  Eigen::Vector3d accel_world_ = Eigen::Vector3d::Zero();  // deterministic part
  Eigen::Vector3d kick_ = Eigen::Vector3d::Zero();         // linear process noise held over the next step
  ImuSample imu_;
  RateThrustCommand cmd_;
  double t_ = 0, reset_t_ = 0, arm_time_;
  bool armed_ = false;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace dr
