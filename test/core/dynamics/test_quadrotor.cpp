// Physics checks of the FlightGoggles quadrotor model (dynamics/quadrotor).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "dynamics/quadrotor.h"

using namespace dr;

namespace {

VehicleParams loadParams(bool noise = false) {
  VehicleParams p = VehicleParams::fromYaml(YamlFile::load(DR_SOURCE_DIR "/config/vehicle/flightgoggles.yaml"));
  p.process_noise = noise;
  p.imu_noise = noise;
  return p;
}

RateThrustCommand cmd(double thrust, const Eigen::Vector3d& rates = Eigen::Vector3d::Zero()) {
  RateThrustCommand c;
  c.thrust = thrust;
  c.rates = rates;
  return c;
}

// Reset at p0, wait out the reset timeout, arm (hover thrust 9.81 N is below the arming
// thrust 9.9 N) and switch to hover thrust before the first step.
void armAt(Quadrotor& quad, const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0 = Eigen::Quaterniond::Identity()) {
  quad.reset(p0, q0, 0.0);
  while (quad.time() <= quad.params().reset_timeout + 1e-9) quad.step();  // arming is strictly after it
  ASSERT_TRUE(quad.setCommand(cmd(quad.params().hoverThrust())));
  ASSERT_FALSE(quad.armed());
  ASSERT_TRUE(quad.setCommand(cmd(quad.params().min_arming_thrust)));
  ASSERT_TRUE(quad.armed());
  ASSERT_TRUE(quad.setCommand(cmd(quad.params().hoverThrust())));
}

void run(Quadrotor& quad, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / quad.params().dt));
  for (int i = 0; i < n; ++i) quad.step();
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(VehicleParams, LoadsFlightGogglesNumbers) {
  const VehicleParams p = loadParams();
  EXPECT_DOUBLE_EQ(p.mass, 1.0);
  EXPECT_NEAR(p.dt, 1.0 / 960.0, 1e-15);
  EXPECT_NEAR(p.maxThrust(), 36.98, 0.01);
  EXPECT_NEAR(p.hoverPropSpeed(), 1133.0, 1.0);
  EXPECT_EQ(p.integrator, VehicleParams::Integrator::Euler);
  EXPECT_DOUBLE_EQ(p.kp.x(), 9.0);
  EXPECT_DOUBLE_EQ(p.integral_bound.z(), 1000.0);
}

TEST(VehicleParams, BadValuesNameFileKeyAndValue) {
  std::string text = R"(vehicle: {mass: -1.0}
)";
  std::string e = errorOf([&] { VehicleParams::fromYaml(YamlFile::fromString(text, "veh.yaml")); });
  EXPECT_NE(e.find("veh.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("vehicle.mass"), std::string::npos) << e;
  EXPECT_NE(e.find("-1"), std::string::npos) << e;
  // A complete file with one bad enum.
  YamlFile good = YamlFile::load(DR_SOURCE_DIR "/config/vehicle/flightgoggles.yaml");
  YAML::Node n = YAML::Clone(good.node());
  n["integration"]["method"] = "midpoint";
  e = errorOf([&] { VehicleParams::fromYaml(YamlFile(n, "v2.yaml", "")); });
  EXPECT_NE(e.find("integration.method"), std::string::npos) << e;
  EXPECT_NE(e.find("midpoint"), std::string::npos) << e;
  n = YAML::Clone(good.node());
  n["rate_pid"]["kp"] = YAML::Load("[9, 9]");
  e = errorOf([&] { VehicleParams::fromYaml(YamlFile(n, "v3.yaml", "")); });
  EXPECT_NE(e.find("rate_pid.kp"), std::string::npos) << e;
}

// FlightGoggles' flightgoggles_uav_dynamics_node (proceedState): with rotors FL, BL, BR, FR,
//   roll  = l kT / Jx ( w0^2 + w1^2 - w2^2 - w3^2)
//   pitch = l kT / Jy (-w0^2 + w1^2 + w2^2 - w3^2)
//   yaw   = kQ / Jz   (-w0^2 + w1^2 - w2^2 + w3^2)
// with l = moment_arm itself. One Euler step from rest at given rotor speeds gives these exactly.
TEST(Quadrotor, TorquesAreFlightGogglesEquations) {
  const VehicleParams p = loadParams();
  const double l = p.moment_arm, kT = p.thrust_coefficient, kQ = p.torque_coefficient;
  const std::vector<Eigen::Vector4d> speeds = {{1300, 1100, 900, 1000}, {2200, 0, 2200, 0}, {800, 1500, 1200, 1900}};
  for (const Eigen::Vector4d& w : speeds) {
    Quadrotor quad(p, 1);
    armAt(quad, Eigen::Vector3d(0, 0, 50));
    Quadrotor::State s = quad.state();
    s.rotor_speed = w;
    quad.setState(s);
    quad.step();
    const Eigen::Vector4d w2 = w.cwiseAbs2();
    const Eigen::Vector3d alpha(l * kT / p.inertia(0) * (w2(0) + w2(1) - w2(2) - w2(3)),
                                l * kT / p.inertia(1) * (-w2(0) + w2(1) + w2(2) - w2(3)),
                                kQ / p.inertia(2) * (-w2(0) + w2(1) - w2(2) + w2(3)));
    const Eigen::Vector3d got = quad.state().w / p.dt;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(got(i), alpha(i), 1e-9 * std::max(1.0, alpha.norm())) << "axis " << i;
  }
}

// The mixer is FlightGoggles' allocation: a positive yaw-rate command speeds up BL and FR
// (motorSpeedsSquared +Mz / (4 kQ)), a positive roll command FL and BL, a positive pitch BL and BR.
TEST(Quadrotor, MixerSpeedsUpTheRotorsFlightGogglesDoes) {
  const VehicleParams p = loadParams();
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector4d>> cases = {
      {{1, 0, 0}, {1, 1, -1, -1}}, {{0, 1, 0}, {-1, 1, 1, -1}}, {{0, 0, 1}, {-1, 1, -1, 1}}};
  for (const auto& [rates, sign] : cases) {
    Quadrotor quad(p, 1);
    armAt(quad, Eigen::Vector3d(0, 0, 50));
    quad.setCommand(cmd(p.hoverThrust(), rates));
    quad.step();
    const Eigen::Vector4d d = quad.rotorSpeedCommand() - Eigen::Vector4d::Constant(p.hoverPropSpeed());
    for (int i = 0; i < 4; ++i) EXPECT_GT(d(i) * sign(i), 1.0) << "rotor " << i << " rates " << rates.transpose();
  }
}

TEST(Quadrotor, DoesNotMoveOrArmBeforeTimeout) {
  Quadrotor quad(loadParams(), 1);
  const Eigen::Vector3d p0(1, 2, 3);
  quad.reset(p0, Eigen::Quaterniond::Identity());
  quad.step();
  EXPECT_TRUE(quad.setCommand(cmd(20.0)));  // too early: 1 step after reset
  EXPECT_FALSE(quad.armed());
  run(quad, 0.2);
  EXPECT_FALSE(quad.armed());
  EXPECT_EQ(quad.state().p, p0);
  EXPECT_TRUE(quad.setCommand(cmd(9.0)));  // below the arming thrust
  EXPECT_FALSE(quad.armed());
  EXPECT_TRUE(quad.setCommand(cmd(9.9)));
  EXPECT_TRUE(quad.armed());
  EXPECT_NEAR(quad.armTime(), quad.time(), 1e-12);
  // At rest: an ideal accelerometer reads +g along body z.
  EXPECT_NEAR(quad.specificForceBody().z(), 9.81, 1e-12);
}

TEST(Quadrotor, HoverHoldsPosition) {
  for (auto integ : {VehicleParams::Integrator::Euler, VehicleParams::Integrator::RK4}) {
    VehicleParams p = loadParams();
    p.integrator = integ;
    Quadrotor quad(p, 1);
    const Eigen::Vector3d p0(0, 0, 5);
    armAt(quad, p0, Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ())));
    run(quad, 10.0);
    EXPECT_LT((quad.state().p - p0).norm(), 0.01);
    EXPECT_NEAR(quad.specificForceBody().z(), 9.81, 1e-6);
  }
}

// Thrust 0 after arming: rotors spin down as w_h exp(-t/tau), thrust as g exp(-2t/tau).
TEST(Quadrotor, FreeFallMatchesGravity) {
  VehicleParams p = loadParams();
  p.drag_coefficient = 0.0;
  p.integrator = VehicleParams::Integrator::RK4;
  Quadrotor quad(p, 1);
  armAt(quad, Eigen::Vector3d(0, 0, 100));
  quad.setCommand(cmd(0.0));
  const double T = 2.0, g = p.gravity, h = p.motor_time_constant / 2.0;
  run(quad, T);
  const double z = 100 - g * T * T / 2 + g * h * T - g * h * h * (1 - std::exp(-T / h));
  EXPECT_NEAR(quad.state().p.z(), z, 1e-3);
  EXPECT_NEAR(quad.state().v.z(), -g * T + g * h * (1 - std::exp(-T / h)), 1e-3);
  EXPECT_NEAR(quad.state().rotor_speed(0), p.hoverPropSpeed() * std::exp(-T / p.motor_time_constant), 1e-3);
  EXPECT_NEAR(quad.specificForceBody().norm(), 0.0, 1e-6);
  // Euler (FlightGoggles) is first order: p lags by g T dt / 2 = 1.0 cm, and the discrete motor
  // decay adds 2.6 % to the thrust impulse g tau / 2 (0.5 cm over 2 s).
  p.integrator = VehicleParams::Integrator::Euler;
  Quadrotor euler(p, 1);
  armAt(euler, Eigen::Vector3d(0, 0, 100));
  euler.setCommand(cmd(0.0));
  run(euler, T);
  EXPECT_NEAR(euler.state().p.z(), z, 0.02);
  EXPECT_GT(euler.state().p.z(), z);
  // With drag the fall settles at the terminal speed sqrt(g / c).
  p.drag_coefficient = loadParams().drag_coefficient;
  Quadrotor drag(p, 1);
  armAt(drag, Eigen::Vector3d(0, 0, 100));
  drag.setCommand(cmd(0.0));
  run(drag, 8.0);
  EXPECT_NEAR(drag.state().v.z(), -std::sqrt(g / p.drag_coefficient), 0.01 * std::sqrt(g / p.drag_coefficient));
}

// Full thrust, pitched so that the vertical component carries the weight: the horizontal
// speed settles where drag c v^2 equals the horizontal thrust, v = (sqrt(T^2 - (m g)^2) / (m c))^(1/2).
TEST(Quadrotor, FullThrustLevelFlightReachesDragLimitedTopSpeed) {
  for (auto integ : {VehicleParams::Integrator::Euler, VehicleParams::Integrator::RK4}) {
    VehicleParams p = loadParams();
    p.integrator = integ;
    Quadrotor quad(p, 1);
    armAt(quad, Eigen::Vector3d(0, 0, 50));
    const double T = p.maxThrust(), W = p.hoverThrust();
    const double pitch = std::acos(W / T);
    const double v_top = std::sqrt(std::sqrt(T * T - W * W) / (p.mass * p.drag_coefficient));
    Quadrotor::State s = quad.state();
    s.q = Eigen::Quaterniond(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()));  // thrust tilts to +x
    s.rotor_speed.setConstant(p.max_prop_speed);
    quad.setState(s);
    quad.setCommand(cmd(T));
    run(quad, 8.0);
    EXPECT_NEAR(v_top, 18.9, 0.05);
    EXPECT_NEAR(quad.state().v.x(), v_top, 0.01 * v_top);
    EXPECT_LT(std::abs(quad.state().v.z()), 0.05);
    EXPECT_LT(std::abs(quad.state().p.z() - 50.0), 0.2);
    std::printf("[ top speed ] analytic %.3f m/s, simulated %.3f m/s\n", v_top, quad.state().v.x());
  }
}

namespace {

// Independent reference for a rate step on one axis: the continuous-time model (2nd-order
// low-pass, PID on the filtered rate, torque = J alpha, mixed onto 4 first-order motors with
// F = kT w^2) integrated with a 1 us explicit Euler step. Returns the rate at every 1/960 s.
std::vector<double> referenceRateStep(const VehicleParams& p, int axis, double r, double seconds) {
  const Eigen::Matrix<double, 2, 4> lev = Quadrotor::rotorLevers(p.moment_arm);
  const Eigen::Vector4d sgn = Quadrotor::yawSigns();
  // Per-rotor torque per unit w^2 on this axis, and the command split: the 4 rotors change
  // w^2 by +-d with d = tau / (4 |lever|), thrust unchanged.
  Eigen::Vector4d lever;
  for (int i = 0; i < 4; ++i)
    lever(i) = axis < 2 ? p.thrust_coefficient * lev(axis, i) : p.torque_coefficient * sgn(i);
  const double J = p.inertia(axis), wh2 = p.hoverThrust() / (4 * p.thrust_coefficient);
  double x = 0, xd = 0, integ = 0, w = 0;
  Eigen::Vector4d rotor = Eigen::Vector4d::Constant(std::sqrt(wh2));
  const double h = 1e-6;
  const int per_sample = static_cast<int>(std::lround(p.dt / h));
  std::vector<double> out;
  const int samples = static_cast<int>(std::lround(seconds / p.dt));
  for (int k = 0; k < samples; ++k) {
    for (int j = 0; j < per_sample; ++j) {
      const double alpha = p.kp(axis) * (r - x) + p.ki(axis) * integ - p.kd(axis) * xd;
      const double tau_cmd = J * alpha;
      double tau = 0;
      Eigen::Vector4d dr;
      for (int i = 0; i < 4; ++i) {
        const double w2c = std::max(0.0, wh2 + tau_cmd / (4 * lever(i)));
        const double wc = std::min(std::sqrt(w2c), p.max_prop_speed);
        dr(i) = (wc - rotor(i)) / p.motor_time_constant;
        tau += lever(i) * rotor(i) * rotor(i);
      }
      const double xdd = p.lpf_gain_p * (w - x) - p.lpf_gain_q * xd;
      w += h * tau / J;
      x += h * xd;
      xd += h * xdd;
      integ += h * (r - x);
      rotor += h * dr;
    }
    out.push_back(w);
  }
  return out;
}

double riseTime(const std::vector<double>& y, double final_value, double dt) {
  double t10 = -1, t90 = -1;
  for (size_t k = 0; k < y.size(); ++k) {
    if (t10 < 0 && y[k] >= 0.1 * final_value) t10 = (k + 1) * dt;
    if (t90 < 0 && y[k] >= 0.9 * final_value) t90 = (k + 1) * dt;
  }
  return t90 - t10;
}

}  // namespace

TEST(Quadrotor, RateStepMatchesIndependentReference) {
  const VehicleParams p = loadParams();
  const double r = 5.0, seconds = 1.5;
  const char* names[] = {"roll", "pitch", "yaw"};
  for (int axis = 0; axis < 3; ++axis) {
    Quadrotor quad(p, 1);
    armAt(quad, Eigen::Vector3d(0, 0, 100));
    Eigen::Vector3d rates = Eigen::Vector3d::Zero();
    rates(axis) = r;
    quad.setCommand(cmd(p.hoverThrust(), rates));
    std::vector<double> sim;
    double cross = 0;
    for (int k = 0; k < static_cast<int>(std::lround(seconds / p.dt)); ++k) {
      quad.step();
      sim.push_back(quad.state().w(axis));
      Eigen::Vector3d other = quad.state().w;
      other(axis) = 0;
      cross = std::max(cross, other.norm());
    }
    const std::vector<double> ref = referenceRateStep(p, axis, r, seconds);
    double max_err = 0;
    for (size_t k = 0; k < sim.size(); ++k) max_err = std::max(max_err, std::abs(sim[k] - ref[k]));
    const double rise_sim = riseTime(sim, r, p.dt), rise_ref = riseTime(ref, r, p.dt);
    std::printf("[ rate step ] %s 5 rad/s: rise 10-90%% sim %.4f s, reference %.4f s, max |error| %.4f rad/s, "
                "w(1.5 s) %.3f\n",
                names[axis], rise_sim, rise_ref, max_err, sim.back());
    EXPECT_LT(max_err, 0.05 * r);
    EXPECT_NEAR(rise_sim, rise_ref, 0.01);
    EXPECT_LT(cross, 1e-6);
    EXPECT_NEAR(sim.back(), r, 0.1 * r);
  }
}

TEST(Quadrotor, EulerAndRk4AgreeOnSmoothManoeuvre) {
  VehicleParams pe = loadParams(), pr = loadParams();
  pe.integrator = VehicleParams::Integrator::Euler;
  pr.integrator = VehicleParams::Integrator::RK4;
  Quadrotor e(pe, 1), k(pr, 1);
  armAt(e, Eigen::Vector3d(0, 0, 20));
  armAt(k, Eigen::Vector3d(0, 0, 20));
  for (int i = 0; i < 3 * 960; ++i) {
    const double t = i * pe.dt;
    const RateThrustCommand c =
        cmd(pe.hoverThrust() * (1.1 + 0.2 * std::sin(3 * t)),
            Eigen::Vector3d(0.8 * std::sin(2 * t), 0.6 * std::cos(1.5 * t), 0.5));
    e.setCommand(c);
    k.setCommand(c);
    e.step();
    k.step();
  }
  EXPECT_GT((e.state().p - Eigen::Vector3d(0, 0, 20)).norm(), 1.0);  // it did move
  EXPECT_LT((e.state().p - k.state().p).norm(), 0.05);
  EXPECT_LT(e.state().q.angularDistance(k.state().q), 0.01);
  EXPECT_LT((e.state().v - k.state().v).norm(), 0.05);
}

TEST(Quadrotor, RejectsInvalidCommands) {
  Quadrotor quad(loadParams(), 1);
  armAt(quad, Eigen::Vector3d(0, 0, 5));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(quad.setCommand(cmd(nan)));
  EXPECT_FALSE(quad.setCommand(cmd(inf)));
  EXPECT_FALSE(quad.setCommand(cmd(-1.0)));
  EXPECT_FALSE(quad.setCommand(cmd(9.81, Eigen::Vector3d(0, nan, 0))));
  EXPECT_FALSE(quad.setCommand(cmd(9.81, Eigen::Vector3d(inf, 0, 0))));
  EXPECT_DOUBLE_EQ(quad.command().thrust, quad.params().hoverThrust());  // the last valid one stays
  EXPECT_TRUE(quad.command().rates.isZero());
  run(quad, 1.0);
  EXPECT_TRUE(quad.state().p.allFinite());
  EXPECT_LT((quad.state().p - Eigen::Vector3d(0, 0, 5)).norm(), 0.01);
  // An invalid command never arms.
  Quadrotor other(loadParams(), 1);
  other.reset(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  run(other, 0.2);
  EXPECT_FALSE(other.setCommand(cmd(inf)));
  EXPECT_FALSE(other.armed());
}

TEST(Quadrotor, SameSeedSameTrajectory) {
  const VehicleParams p = loadParams(true);
  Quadrotor a(p, 42), b(p, 42), c(p, 43);
  for (Quadrotor* q : {&a, &b, &c}) {
    armAt(*q, Eigen::Vector3d(0, 0, 5));
    run(*q, 3.0);
  }
  EXPECT_EQ(a.state().p, b.state().p);
  EXPECT_EQ(a.state().q.coeffs(), b.state().q.coeffs());
  EXPECT_GT((a.state().p - c.state().p).norm(), 1e-6);
  EXPECT_GT((a.state().p - Eigen::Vector3d(0, 0, 5)).norm(), 1e-4);  // noise moved it
}

// Process noise: velocity random walk with variance linear_process_noise per second.
TEST(Quadrotor, ProcessNoiseVarianceGrowsPerSecond) {
  VehicleParams p = loadParams(true);
  p.gravity = 0;  // free floating: no thrust, no gravity, no drag -> v is a pure random walk
  p.drag_coefficient = 0;
  p.min_arming_thrust = 0;
  double sum2 = 0;
  const int runs = 200;
  for (int k = 0; k < runs; ++k) {
    Quadrotor quad(p, 1000 + k);
    quad.reset(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
    run(quad, p.reset_timeout + p.dt);  // arming is strictly after the timeout
    quad.setCommand(cmd(0.0));
    ASSERT_TRUE(quad.armed());
    Quadrotor::State s = quad.state();
    s.rotor_speed.setZero();
    quad.setState(s);
    run(quad, 1.0);
    sum2 += quad.state().v.squaredNorm() / 3.0;
  }
  EXPECT_NEAR(sum2 / runs, p.linear_process_noise, 0.3 * p.linear_process_noise);
}

// The rate loop's low-pass filter is fed the gyro sample the IMU published at the previous step
// (FlightGoggles: lpf_.proceedState(imuMeasurement_.angular_velocity)), not the true rate: the
// filter state follows the recursion on those samples exactly.
TEST(Quadrotor, LowPassFilterIsFedThePreviousGyroSample) {
  VehicleParams p = loadParams();
  p.imu_noise = true;  // the true rate stays 0 at hover; only the gyro samples are not
  Quadrotor quad(p, 3);
  armAt(quad, Eigen::Vector3d(0, 0, 50));
  const double dt = p.dt, gp = p.lpf_gain_p, gq = p.lpf_gain_q, det = gp * dt * dt + gq * dt + 1.0;
  Eigen::Vector3d x = quad.filteredRate(), xd = Eigen::Vector3d::Zero(), max_err = Eigen::Vector3d::Zero();
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d u = quad.imu().gyro;  // published at the previous step
    quad.step();
    const Eigen::Vector3d xd_new = (xd + gp * dt * (u - x)) / det;
    x = (dt * (xd + gq * x) + x + dt * dt * gp * u) / det;
    xd = xd_new;
    max_err = max_err.cwiseMax((quad.filteredRate() - x).cwiseAbs());
  }
  EXPECT_LT(max_err.maxCoeff(), 1e-12);
  EXPECT_GT(quad.filteredRate().norm(), 1e-3);  // the noise did reach the filter
}

// FlightGoggles' accelerometer reads the specific force including the linear process noise, which
// then drives the velocity over the next step: integrating the (noise-free) accelerometer gives the
// velocity exactly, and its variance at hover is q / dt + the sensor's own (0.48 + 0.005 (m/s^2)^2).
TEST(Quadrotor, AccelerometerReadsTheProcessNoiseKick) {
  VehicleParams p = loadParams(true);
  p.imu_noise = false;
  Quadrotor quad(p, 5);
  armAt(quad, Eigen::Vector3d(0, 0, 50));
  quad.step();  // the first sample comes with the first armed step
  double max_residual = 0, max_kick = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d v0 = quad.state().v;
    const Eigen::Vector3d a = quad.state().q * quad.imu().accel - Eigen::Vector3d(0, 0, p.gravity);
    quad.step();
    const Eigen::Vector3d dv = quad.state().v - v0;
    max_residual = std::max(max_residual, (dv - p.dt * a).norm());
    max_kick = std::max(max_kick, dv.norm());
  }
  EXPECT_LT(max_residual, 1e-12);
  EXPECT_GT(max_kick, 1e-4);  // the kicks are there

  VehicleParams n = loadParams(true);  // all noise on
  Quadrotor hover(n, 6);
  armAt(hover, Eigen::Vector3d(0, 0, 50));
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  const int samples = 20000;
  for (int k = 0; k < samples; ++k) {
    hover.step();
    sum += hover.imu().accel;
    sum2 += hover.imu().accel.cwiseAbs2();
  }
  const Eigen::Vector3d var = sum2 / samples - (sum / samples).cwiseAbs2();
  const double expected = n.linear_process_noise / n.dt + n.accel_variance;
  std::printf("[ accelerometer ] variance at hover %.4f %.4f %.4f, expected %.4f (m/s^2)^2\n", var(0), var(1),
              var(2), expected);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(var(i), expected, 0.05 * expected) << "axis " << i;
}

// With the gyro noise in the loop the rotor commands at hover jitter by a few rad/s (FlightGoggles:
// about 4 rad/s RMS); fed the true rate they would move by process noise alone (0.4 rad/s).
TEST(Quadrotor, HoverRotorCommandsCarryTheGyroNoise) {
  const VehicleParams p = loadParams(true);
  Quadrotor quad(p, 8);
  armAt(quad, Eigen::Vector3d(0, 0, 50));
  run(quad, 1.0);
  double sum2 = 0;
  const int samples = 5000;
  for (int k = 0; k < samples; ++k) {
    quad.setCommand(cmd(p.hoverThrust()));
    quad.step();
    sum2 += (quad.rotorSpeedCommand() - Eigen::Vector4d::Constant(p.hoverPropSpeed())).squaredNorm() / 4;
  }
  const double rms = std::sqrt(sum2 / samples);
  std::printf("[ hover ] rotor-command spread %.2f rad/s RMS\n", rms);
  EXPECT_GT(rms, 2.0);
  EXPECT_LT(rms, 8.0);
}
