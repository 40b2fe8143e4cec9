// Command limits of the controllers, all in one place: collective thrust range, tilt limit, body-rate limits, and
// the fail-safe commands. Vehicle constants from config/vehicle/flightgoggles.yaml through this struct (control
// does not link dynamics), the margins from config/controller.yaml.
#pragma once
#include <Eigen/Dense>

#include "common/config.h"
#include "common/types.h"

namespace dr {

struct ControlLimits {
  // Vehicle (config/vehicle/flightgoggles.yaml).
  double mass = 0;              // kg
  double gravity = 0;           // m/s^2
  double drag_coefficient = 0;  // 1/m, a_drag = -c |v| v
  double vehicle_max_thrust = 0;  // N, 4 kT wmax^2
  double arming_thrust = 0;     // N, FlightGoggles arms on the first command >= this
  // Controller margins (config/controller.yaml, section limits).
  double min_thrust = 0;        // N, keeps the rotors spinning (attitude authority)
  double max_thrust = 0;        // N, vehicle_max_thrust * max_thrust_fraction
  double max_tilt = 0;          // rad, angle of the thrust axis from world z
  Eigen::Vector3d rate_command_max = Eigen::Vector3d::Zero();  // rad/s, |p|, |q|, |r|

  // vehicle: the vehicle file (keys vehicle.*); controller: config/controller.yaml (key limits.*).
  static ControlLimits fromYaml(const YamlFile& vehicle, const YamlFile& controller);
  double hoverThrust() const { return mass * gravity; }
};

// Tilt limit on a desired force (N, world): leaning more than max_tilt from world z, its horizontal part is
// shortened, the vertical part (altitude) kept (Faessler et al. 2017: attitude/altitude first). A force with no
// upward part becomes its projection on the tilt-limit direction (>= 0, then the thrust floor applies).
Eigen::Vector3d limitTilt(const Eigen::Vector3d& force, const ControlLimits& limits);

// Collective thrust clamped to [min_thrust, max_thrust]; NaN -> hover thrust.
double clampThrust(double thrust, const ControlLimits& limits);

// Per-axis clamp of body rates to +-rate_command_max; NaN components -> 0.
Eigen::Vector3d clampRates(const Eigen::Vector3d& rates, const ControlLimits& limits);

// Inner-loop compensation: the simulator's rate loop (angular acceleration 9 (omega_cmd - omega_filtered), 30 Hz
// gyro filter) has a ~0.15 s time constant; sending omega_c + (boost - 1)(omega_c - omega) raises its effective
// proportional gain by `boost` (1: omega_c unchanged).
Eigen::Vector3d boostRateCommand(const Eigen::Vector3d& omega_c, const Eigen::Vector3d& omega, double boost);

// Level-hover fail-safe: thrust m g (clamped), zero rates.
RateThrustCommand hoverCommand(const ControlLimits& limits, double t);

// The last step of every controller: thrust and rates clamped, a command with any non-finite field becomes
// hoverCommand. The output is always isValid() and within the limits.
RateThrustCommand applyLimits(const RateThrustCommand& cmd, const ControlLimits& limits);

// Reference holding the state's position and yaw (zero derivatives): the fail-safe before any reference came.
FlatReference holdReference(const VehicleState& state);

// FlightGoggles arms on the first command with thrust >= arming_thrust (9.9 N, above the 9.81 N hover): for
// arm_duration s after the racer's first command the thrust is raised to at least that (controller node, batch racer).
inline double armingThrust(double thrust, double time_since_first_command, double arm_duration,
                           const ControlLimits& limits) {
  return time_since_first_command < arm_duration ? std::max(thrust, limits.arming_thrust) : thrust;
}

}  // namespace dr
