#include "dynamics/vehicle_params.h"

#include <cmath>

namespace dr {

static Eigen::Vector3d positive3(const YamlFile& y, const std::string& key, double min, double max) {
  const std::vector<double> v = y.getDoubles(key, 3);
  for (double x : v)
    if (!(x >= min && x <= max))
      y.fail(key, "value " + std::to_string(x) + " outside the allowed range [" + std::to_string(min) +
                      ", " + std::to_string(max) + "]");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

VehicleParams VehicleParams::fromYaml(const YamlFile& file) {
  VehicleParams p;
  const YamlFile v = file.child("vehicle");
  p.mass = v.getDouble("mass", 1e-3, 1e3);
  p.inertia = positive3(v, "inertia", 1e-8, 1e3);
  p.moment_arm = v.getDouble("moment_arm", 1e-3, 10.0);
  p.motor_time_constant = v.getDouble("motor_time_constant", 1e-4, 10.0);
  p.thrust_coefficient = v.getDouble("thrust_coefficient", 1e-12, 1.0);
  p.torque_coefficient = v.getDouble("torque_coefficient", 1e-12, 1.0);
  p.max_prop_speed = v.getDouble("max_prop_speed", 1.0, 1e5);
  p.drag_coefficient = v.getDouble("drag_coefficient", 0.0, 100.0);
  p.angular_process_noise = v.getDouble("angular_process_noise", 0.0, 100.0);
  p.linear_process_noise = v.getDouble("linear_process_noise", 0.0, 100.0);
  p.min_arming_thrust = v.getDouble("min_arming_thrust", 0.0, 1e4);
  p.reset_timeout = v.getDouble("reset_timeout", 0.0, 100.0);
  p.gravity = v.getDouble("gravity", 0.0, 100.0);
  p.collider_radius = v.getDouble("collider_radius", 0.0, 10.0);
  p.rate_input_max = v.getDouble("rate_input_max", 1.0, 1e4);

  const YamlFile in = file.child("integration");
  p.dt = in.getDouble("dt", 1e-6, 0.1);
  p.integrator = in.getEnum("method", {"euler", "rk4"}) == "rk4" ? Integrator::RK4 : Integrator::Euler;
  p.process_noise = in.getBool("process_noise");

  const YamlFile lpf = file.child("lpf");
  p.lpf_gain_p = lpf.getDouble("gain_p", 1e-6, 1e9);
  p.lpf_gain_q = lpf.getDouble("gain_q", 0.0, 1e6);

  const YamlFile pid = file.child("rate_pid");
  p.kp = positive3(pid, "kp", 0.0, 1e6);
  p.ki = positive3(pid, "ki", 0.0, 1e6);
  p.kd = positive3(pid, "kd", 0.0, 1e6);
  p.integral_bound = positive3(pid, "integral_bound", 0.0, 1e9);

  const YamlFile imu = file.child("imu");
  p.accel_variance = imu.getDouble("accelerometer_variance", 0.0, 100.0);
  p.gyro_variance = imu.getDouble("gyroscope_variance", 0.0, 100.0);

  if (p.maxThrust() < p.hoverThrust())
    file.fail("vehicle.max_prop_speed", "max thrust " + std::to_string(p.maxThrust()) +
                                            " N is below the weight " + std::to_string(p.hoverThrust()) + " N");
  return p;
}

double VehicleParams::hoverPropSpeed() const { return std::sqrt(hoverThrust() / (4.0 * thrust_coefficient)); }

}  // namespace dr
