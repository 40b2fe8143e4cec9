// vehicle_probe: the figures that pin the simulated airframe and its sensors down, as YAML, to compare
// with FlightGoggles' (docs/results.md "Simulator"). ROS-free: the simulator core only.
//   vehicle_probe [--vehicle config/vehicle/flightgoggles.yaml] [--data DIR]
// - hover rotor speed (analytic sqrt(m g / 4 kT), and the rotors after 2 s of hover)
// - rate-step rise times, 10-90 %, noise off, from hover: roll 10 rad/s at 34 N collective; the same with
//   4 rad/s yaw on top (the yaw axis's rise); a small 5 rad/s roll step at m g
// - top level speed at full thrust (drag balance, analytic)
// - accelerometer and gyro variance per axis at hover (the simulator's IMU samples, 10 s, noise on), and
//   the rotor-command spread there (RMS of the commands about the hover speed: the gyro noise in the loop)
// - beacon latency (render to arrival) of the simulator's camera
#include <cmath>
#include <cstdio>

#include "sim/simulator.h"

namespace {

using namespace dr;

// Noise-free vehicle at 100 m, armed and settled at hover.
Quadrotor hovering(VehicleParams p) {
  p.angular_process_noise = 0.0;
  p.linear_process_noise = 0.0;
  p.imu_noise = false;
  Quadrotor q(p, 1);
  q.reset(Eigen::Vector3d(0, 0, 100), Eigen::Quaterniond::Identity());
  const double arm = std::max(p.hoverThrust(), p.min_arming_thrust + 1e-3);
  while (q.time() < p.reset_timeout + 2.0) {  // arming thrust until armed, then m g
    q.setCommand(RateThrustCommand{q.time(), Eigen::Vector3d::Zero(), q.armed() ? p.hoverThrust() : arm});
    q.step();
  }
  return q;
}

// 10-90 % rise time of body rate `axis` after a step command (rates, thrust) from hover.
double riseTime(const VehicleParams& p, const Eigen::Vector3d& rates, double thrust, int axis) {
  Quadrotor q = hovering(p);
  const double target = rates(axis), t0 = q.time();
  double t10 = -1, t90 = -1;
  while (q.time() - t0 < 2.0 && t90 < 0) {
    q.setCommand(RateThrustCommand{q.time(), rates, thrust});
    q.step();
    const double w = q.state().w(axis);
    if (t10 < 0 && w >= 0.1 * target) t10 = q.time() - t0;
    if (t90 < 0 && w >= 0.9 * target) t90 = q.time() - t0;
  }
  return t90 < 0 ? NAN : t90 - t10;
}

int usage(const char* msg) {
  std::fprintf(stderr, "vehicle_probe: %s\nusage: vehicle_probe [--vehicle FILE] [--data DIR]\n", msg);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string vehicle = repositoryRoot() + "/config/vehicle/flightgoggles.yaml", data;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage(("missing value after " + a).c_str());
    if (a == "--vehicle") vehicle = argv[++i];
    else if (a == "--data") data = argv[++i];
    else return usage(("unknown option " + a).c_str());
  }
  try {
    const SimParams sp = SimParams::fromYaml(YamlFile::load(vehicle));
    const VehicleParams& p = sp.vehicle;

    const Eigen::Vector4d rotors = hovering(p).state().rotor_speed;

    const double roll10 = riseTime(p, Eigen::Vector3d(10, 0, 0), 34.0, 0);
    const double yaw4 = riseTime(p, Eigen::Vector3d(10, 0, 4), 34.0, 2);
    const double roll5 = riseTime(p, Eigen::Vector3d(5, 0, 0), p.hoverThrust(), 0);

    const double mg = p.hoverThrust(), tmax = p.maxThrust();
    const double top_speed = std::sqrt(std::sqrt(tmax * tmax - mg * mg) / (p.mass * p.drag_coefficient));

    // IMU at hover through the simulator (course: the AlphaPilot final course, for its start pose).
    const std::string dir = alphapilotDataDir(data);
    const Course course = Course::load(dir + "/challenge_final.yaml", dir + "/nominal_gate_locations.yaml");
    SimParams noisy = sp;
    noisy.camera_enabled = false;
    Simulator sim(noisy, course, 7);
    std::vector<Eigen::Vector3d> acc, gyr;
    double spread2 = 0;
    while (sim.time() < 12.0) {
      // A slow climb (0.05 m/s^2) off the ground: a constant offset, not variance.
      const double thrust = sim.time() < 0.5 ? p.min_arming_thrust + 0.01 : p.mass * (p.gravity + 0.05);
      sim.setCommand(RateThrustCommand{sim.time(), Eigen::Vector3d::Zero(), thrust});
      const Simulator::StepOutput out = sim.step();
      if (out.finished) break;
      if (out.imu && sim.time() > 2.0) {
        acc.push_back(out.imu_sample.accel);
        gyr.push_back(out.imu_sample.gyro);
        const Eigen::Vector4d c = sim.quadrotor().rotorSpeedCommand();
        spread2 += (c.array() - c.mean()).square().sum() / 4;
      }
    }
    auto variance = [](const std::vector<Eigen::Vector3d>& x) {  // per axis, of the sample (n - 1)
      const Eigen::Map<const Eigen::Matrix3Xd> m(x[0].data(), 3, static_cast<Eigen::Index>(x.size()));
      return Eigen::Vector3d((m.colwise() - m.rowwise().mean()).rowwise().squaredNorm() / (x.size() - 1.0));
    };
    if (acc.size() < 1000) throw std::runtime_error("the hover run for the IMU ended early");
    const Eigen::Vector3d va = variance(acc), vg = variance(gyr);

    std::printf("# vehicle_probe %s\n", vehicle.c_str());
    std::printf("hover_rotor_speed: {analytic: %.2f, simulated: [%.2f, %.2f, %.2f, %.2f]}  # rad/s\n",
                p.hoverPropSpeed(), rotors(0), rotors(1), rotors(2), rotors(3));
    std::printf("rate_step_rise_time:  # s, 10-90 %%, noise off, from hover\n");
    std::printf("  roll_10_at_34N: %.4f\n", roll10);
    std::printf("  yaw_4_on_roll_10_at_34N: %.4f\n", yaw4);
    std::printf("  roll_5_at_hover: %.4f\n", roll5);
    std::printf("top_level_speed: %.3f  # m/s, full thrust %.2f N against drag %.3f |v| v\n", top_speed, tmax,
                p.drag_coefficient);
    std::printf("imu_variance_at_hover:  # per axis, %zu samples of the simulator's IMU\n", acc.size());
    std::printf("  accelerometer: [%.5f, %.5f, %.5f]  # (m/s^2)^2\n", va(0), va(1), va(2));
    std::printf("  gyroscope: [%.5f, %.5f, %.5f]  # (rad/s)^2\n", vg(0), vg(1), vg(2));
    std::printf("rotor_command_spread_at_hover: %.2f  # rad/s RMS about the four commands' mean\n",
                std::sqrt(spread2 / static_cast<double>(acc.size())));
    std::printf("beacon_latency: %.5f  # s, render to arrival (camera.latency)\n", sp.camera.latency);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vehicle_probe: %s\n", e.what());
    return 1;
  }
  return 0;
}
