#include "control/limits.h"

#include <algorithm>
#include <cmath>

namespace dr {

ControlLimits ControlLimits::fromYaml(const YamlFile& vehicle, const YamlFile& controller) {
  ControlLimits l;
  const YamlFile v = vehicle.child("vehicle");
  l.mass = v.getDouble("mass", 0.01, 100.0);
  l.gravity = v.getDouble("gravity", 0.0, 100.0);
  l.drag_coefficient = v.getDouble("drag_coefficient", 0.0, 10.0);
  const double kt = v.getDouble("thrust_coefficient", 1e-12, 1.0);
  const double wmax = v.getDouble("max_prop_speed", 1.0, 1e5);
  l.vehicle_max_thrust = 4.0 * kt * wmax * wmax;
  l.arming_thrust = v.getDouble("min_arming_thrust", 0.0, 1000.0);

  const YamlFile c = controller.child("limits");
  l.min_thrust = c.getDouble("min_thrust", 0.0, l.hoverThrust());
  l.max_thrust = c.getDouble("max_thrust_fraction", 0.1, 1.0) * l.vehicle_max_thrust;
  if (l.max_thrust <= l.hoverThrust())
    c.fail("max_thrust_fraction", "max thrust " + std::to_string(l.max_thrust) +
                                      " N does not exceed the hover thrust m g");
  l.max_tilt = c.getDouble("max_tilt_deg", 1.0, 89.0) * M_PI / 180.0;
  l.rate_command_max = c.getVector3("rate_command_max");
  if (!(l.rate_command_max.array() > 0.0).all() || !(l.rate_command_max.array() <= 100.0).all())
    c.fail("rate_command_max", "each rate limit must be in (0, 100] rad/s");
  return l;
}

Eigen::Vector3d limitTilt(const Eigen::Vector3d& force, const ControlLimits& limits) {
  if (!force.allFinite()) return Eigen::Vector3d(0, 0, limits.hoverThrust());
  const Eigen::Vector2d h = force.head<2>();
  const double hn = h.norm();
  const double tan_max = std::tan(limits.max_tilt);
  if (force.z() > 0.0 && hn <= force.z() * tan_max) return force;  // inside the cone
  if (hn < 1e-9) return Eigen::Vector3d(0, 0, std::max(force.z(), 0.0));  // straight down
  // Unit direction on the cone's surface, same heading as the horizontal part.
  const Eigen::Vector3d d(std::sin(limits.max_tilt) * h.x() / hn,
                          std::sin(limits.max_tilt) * h.y() / hn, std::cos(limits.max_tilt));
  if (force.z() > 0.0) return d * (force.z() / d.z());  // keep the vertical part
  return d * std::max(force.dot(d), 0.0);
}

double clampThrust(double thrust, const ControlLimits& limits) {
  return std::clamp(std::isfinite(thrust) ? thrust : limits.hoverThrust(), limits.min_thrust, limits.max_thrust);
}

Eigen::Vector3d clampRates(const Eigen::Vector3d& rates, const ControlLimits& limits) {
  Eigen::Vector3d r;
  for (int i = 0; i < 3; ++i)
    r[i] = std::isfinite(rates[i]) ? std::clamp(rates[i], -limits.rate_command_max[i], limits.rate_command_max[i]) : 0.0;
  return r;
}

Eigen::Vector3d boostRateCommand(const Eigen::Vector3d& omega_c, const Eigen::Vector3d& omega, double boost) {
  if (boost == 1.0) return omega_c;
  return omega_c + (boost - 1.0) * (omega_c - omega);
}

RateThrustCommand hoverCommand(const ControlLimits& limits, double t) {
  return {std::isfinite(t) ? t : 0.0, Eigen::Vector3d::Zero(), clampThrust(limits.hoverThrust(), limits)};
}

RateThrustCommand applyLimits(const RateThrustCommand& cmd, const ControlLimits& limits) {
  if (!cmd.rates.allFinite() || !std::isfinite(cmd.thrust)) return hoverCommand(limits, cmd.t);
  return {cmd.t, clampRates(cmd.rates, limits), clampThrust(cmd.thrust, limits)};
}

FlatReference holdReference(const VehicleState& state) {
  FlatReference r;
  r.t = state.t;
  r.p = state.p;
  r.yaw = yawOf(state.q);
  return r;
}

}  // namespace dr
