// Thesis experiments 8.1 / 8.2: fly a horizontal circle of radius R at speed v with either controller on the simulator
// core (dr::Quadrotor, process noise as configured). Reference: smooth ramp-up of the speed (quintic smoothstep,
// continuous jerk) then constant speed, exact p, v, a, j; yaw along the velocity.
//
//   circle_experiment --controller geometric --speed 15 --radius 10 --laps 3 --csv flight.csv
//   circle_experiment --controller small_angle --sweep 3:1:10   (first speed above 0.5 m RMS)
//
// Errors are measured over the constant-speed laps only.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <vector>

#include "control/controller.h"
#include "dynamics/quadrotor.h"

using namespace dr;

namespace {

struct Options {
  std::string controller = "geometric";
  std::string config = repositoryRoot() + "/config/controller.yaml";
  std::string vehicle = repositoryRoot() + "/config/vehicle/flightgoggles.yaml";
  double speed = 10.0, radius = 10.0, altitude = 5.0, laps = 3.0;
  double ramp = -1.0;  // s; < 0: automatic (peak tangential acceleration 3 m/s^2, >= 2 s)
  double rate = 0.0;   // Hz, controller rate; 0 = every physics step
  std::string csv;
  ControllerOverrides overrides;
  bool noise = true;
  uint64_t seed = 1;
  double sweep_from = 0, sweep_step = 0, sweep_to = 0;
  double rms_limit = 0.5;  // m, for --sweep
  int step_axis = -1;      // --step x|y|z: 1 m step response from hover instead of the circle
};

// Speed profile v(t) = V sigma(t / T), sigma the quintic smoothstep; s(t) its integral.
struct CircleReference {
  double V, R, T, z;
  FlatReference at(double t) const {
    double s, sd, sdd, sddd;
    if (t <= 0) {
      s = sd = sdd = sddd = 0;
    } else if (t < T) {
      const double x = t / T;
      s = V * T * (std::pow(x, 6) - 3 * std::pow(x, 5) + 2.5 * std::pow(x, 4));
      sd = V * (6 * std::pow(x, 5) - 15 * std::pow(x, 4) + 10 * std::pow(x, 3));
      sdd = V / T * (30 * std::pow(x, 4) - 60 * std::pow(x, 3) + 30 * x * x);
      sddd = V / (T * T) * (120 * std::pow(x, 3) - 180 * x * x + 60 * x);
    } else {
      s = 0.5 * V * T + V * (t - T);
      sd = V;
      sdd = sddd = 0;
    }
    const double th = s / R;
    const Eigen::Vector3d er(std::cos(th), std::sin(th), 0), et(-std::sin(th), std::cos(th), 0);
    FlatReference r;
    r.t = t;
    r.p = R * er + Eigen::Vector3d(-R, 0, z);  // starts at (0, 0, z) heading +y
    r.v = sd * et;
    r.a = sdd * et - sd * sd / R * er;
    r.j = (sddd - sd * sd * sd / (R * R)) * et - 3 * sd * sdd / R * er;
    r.yaw = wrapAngle(th + M_PI / 2);
    r.yaw_rate = sd / R;
    return r;
  }
};

struct Result {
  bool diverged = false;
  Eigen::Vector3d max_abs = Eigen::Vector3d::Zero(), mean_abs = Eigen::Vector3d::Zero();
  double rms = 0, speed = 0, max_thrust = 0, ramp = 0, saturated = 0;  // saturated: fraction of steps at max
};

Result fly(const Options& o, const VehicleParams& vp, const ControlLimits& limits,
           const YamlFile& config, bool write_csv) {
  auto controller = makeController(o.controller, config, limits, o.overrides);
  VehicleParams params = vp;
  params.process_noise = params.process_noise && o.noise;
  params.imu_noise = o.noise;  // the gyro noise reaches the rate loop (as in FlightGoggles)
  Quadrotor quad(params, o.seed);
  CircleReference ref{o.speed, o.radius, o.ramp, o.altitude};
  if (o.step_axis >= 0) ref = CircleReference{0.0, o.radius, 0.0, o.altitude};
  if (ref.T < 0) ref.T = std::max(2.0, 1.875 * o.speed / 3.0);
  const FlatReference r0 = ref.at(0);
  quad.reset(r0.p, Eigen::Quaternion<double>(Eigen::AngleAxisd(r0.yaw, Eigen::Vector3d::UnitZ())), 0.0);

  const double dt = params.dt;
  const double t_arm = params.reset_timeout;  // reference time 0 = arming
  const double t_end = o.step_axis >= 0 ? t_arm + 1.0 + o.laps : t_arm + ref.T + o.laps * 2 * M_PI * o.radius / o.speed;
  const int every = o.rate > 0 ? std::max(1, int(std::lround(1.0 / (o.rate * dt)))) : 1;

  std::ofstream csv;
  if (write_csv) {
    csv.open(o.csv);
    if (!csv) throw std::runtime_error("cannot write " + o.csv);
    csv << "t,ref_x,ref_y,ref_z,x,y,z,ref_vx,ref_vy,ref_vz,vx,vy,vz,thrust,p_cmd,q_cmd,r_cmd,"
           "roll,pitch,yaw,err_x,err_y,err_z\n";
  }
  Result res;
  res.ramp = ref.T;
  long n = 0, sat = 0, k = 0;
  double sum_sq = 0, sum_speed = 0;
  RateThrustCommand cmd = hoverCommand(limits, 0);
  while (quad.time() < t_end - 1e-9) {
    const double t = quad.time() - t_arm;
    FlatReference r = ref.at(t);
    if (o.step_axis >= 0 && t >= 1.0) r.p[o.step_axis] += 1.0;
    if (k % every == 0) {
      const VehicleState s = quad.vehicleState();
      cmd = quad.armed() || t >= -1e-9 ? controller->compute(s, r) : hoverCommand(limits, s.t);
      if (!quad.armed() && t >= -1e-9) cmd.thrust = std::max(cmd.thrust, limits.arming_thrust);
      if (!quad.setCommand(cmd)) throw std::runtime_error("controller produced an invalid command");
    }
    quad.step();
    ++k;
    const auto& st = quad.state();
    FlatReference rn = ref.at(quad.time() - t_arm);
    if (o.step_axis >= 0 && quad.time() - t_arm >= 1.0) rn.p[o.step_axis] += 1.0;
    const Eigen::Vector3d e = st.p - rn.p;
    if (!e.allFinite() || e.norm() > 50.0) {
      res.diverged = true;
      break;
    }
    if (quad.time() - t_arm >= ref.T) {
      ++n;
      res.max_abs = res.max_abs.cwiseMax(e.cwiseAbs());
      res.mean_abs += e.cwiseAbs();
      sum_sq += e.squaredNorm();
      sum_speed += st.v.norm();
      res.max_thrust = std::max(res.max_thrust, cmd.thrust);
      if (cmd.thrust >= limits.max_thrust - 1e-9) ++sat;
    }
    if (write_csv && k % 4 == 0) {
      const Eigen::Matrix3d R = st.q.toRotationMatrix();
      const double roll = std::atan2(R(2, 1), R(2, 2)), pitch = std::asin(-R(2, 0));
      const double row[] = {quad.time() - t_arm, rn.p.x(), rn.p.y(), rn.p.z(), st.p.x(), st.p.y(), st.p.z(),
                            rn.v.x(), rn.v.y(), rn.v.z(), st.v.x(), st.v.y(), st.v.z(), cmd.thrust, cmd.rates.x(),
                            cmd.rates.y(), cmd.rates.z(), roll, pitch, yawOf(st.q), e.x(), e.y(), e.z()};
      for (size_t c = 0; c < std::size(row); ++c) csv << (c ? "," : "") << row[c];
      csv << '\n';
    }
  }
  if (n > 0) {
    res.mean_abs /= n;
    res.rms = std::sqrt(sum_sq / n);
    res.speed = sum_speed / n;
    res.saturated = double(sat) / n;
  }
  return res;
}

void usage() {
  std::cerr << "usage: circle_experiment [--controller small_angle|geometric] [--speed m/s] "
               "[--radius m] [--laps n] [--csv file] [--no-feedforward] [--drag-ff] "
               "[--rate Hz] [--ramp s] [--altitude m] [--no-noise] [--seed n] [--config file] "
               "[--vehicle file] [--sweep from:step:to] [--rms-limit m] [--step x|y|z]\n"
               "--step: 1 m step at t = 1 s, held for --laps seconds (errors over the whole run)\n";
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const std::map<std::string, double*> numbers{{"--speed", &o.speed}, {"--radius", &o.radius}, {"--laps", &o.laps},
      {"--rate", &o.rate}, {"--ramp", &o.ramp}, {"--altitude", &o.altitude}, {"--rms-limit", &o.rms_limit}};
  const std::map<std::string, std::string*> texts{
      {"--controller", &o.controller}, {"--csv", &o.csv}, {"--config", &o.config}, {"--vehicle", &o.vehicle}};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage();
      return argv[++i];
    };
    auto num = [&]() {
      const std::string s = next();
      char* end;
      const double v = std::strtod(s.c_str(), &end);
      if (*end || !std::isfinite(v)) {
        std::cerr << "bad number for " << a << ": " << s << "\n";
        std::exit(2);
      }
      return v;
    };
    if (numbers.count(a)) *numbers.at(a) = num();
    else if (texts.count(a)) *texts.at(a) = next();
    else if (a == "--no-feedforward") o.overrides.feedforward = false;
    else if (a == "--feedforward") o.overrides.feedforward = true;
    else if (a == "--drag-ff") o.overrides.drag_feedforward = true;
    else if (a == "--no-drag-ff") o.overrides.drag_feedforward = false;
    else if (a == "--no-noise") o.noise = false;
    else if (a == "--seed") o.seed = uint64_t(num());
    else if (a == "--step") {
      const std::string ax = next();
      o.step_axis = ax == "x" ? 0 : ax == "y" ? 1 : ax == "z" ? 2 : -1;
      if (o.step_axis < 0) usage();
    }
    else if (a == "--sweep") {
      const std::string s = next();
      if (std::sscanf(s.c_str(), "%lf:%lf:%lf", &o.sweep_from, &o.sweep_step, &o.sweep_to) != 3 || o.sweep_step <= 0)
        usage();
    } else usage();
  }
  if (o.speed <= 0 || o.radius <= 0 || o.laps <= 0 || o.rate < 0) usage();
  try {
    const YamlFile vehicle = YamlFile::load(o.vehicle), config = YamlFile::load(o.config);
    const VehicleParams vp = VehicleParams::fromYaml(vehicle);
    const ControlLimits limits = ControlLimits::fromYaml(vehicle, config);
    auto probe = makeController(o.controller, config, limits, o.overrides);  // validates the kind

    std::printf("controller %s, radius %.1f m, %.1f laps, control rate %s, noise %s, max thrust %.2f N\n",
                o.controller.c_str(), o.radius, o.laps,
                o.rate > 0 ? (std::to_string(o.rate) + " Hz").c_str() : "960 Hz",
                vp.process_noise && o.noise ? "on" : "off", limits.max_thrust);
    std::printf("%8s %8s | %6s %6s %6s | %6s %6s %6s | %7s | %7s %6s %5s\n", "v [m/s]", "ach.", "max x", "max y",
                "max z", "mean x", "mean y", "mean z", "RMS 3D", "T max", "sat%", "ramp");
    std::vector<double> speeds{o.speed};
    if (o.sweep_step > 0) {
      speeds.clear();
      for (double v = o.sweep_from; v <= o.sweep_to + 1e-9; v += o.sweep_step) speeds.push_back(v);
    }
    double first_exceed = NAN;
    for (double v : speeds) {
      Options oi = o;
      oi.speed = v;
      const Result r = fly(oi, vp, limits, config, !o.csv.empty() && speeds.size() == 1);
      if (r.diverged) {
        std::printf("%8.2f  diverged (error > 50 m)\n", v);
      } else {
        std::printf("%8.2f %8.2f | %6.3f %6.3f %6.3f | %6.3f %6.3f %6.3f | %7.3f | %7.2f %6.1f %5.1f\n",
                    v, r.speed, r.max_abs.x(), r.max_abs.y(), r.max_abs.z(), r.mean_abs.x(),
                    r.mean_abs.y(), r.mean_abs.z(), r.rms, r.max_thrust, 100 * r.saturated, r.ramp);
      }
      if (std::isnan(first_exceed) && (r.diverged || r.rms > o.rms_limit)) first_exceed = v;
      std::fflush(stdout);
    }
    if (speeds.size() > 1) {
      if (std::isnan(first_exceed))
        std::printf("RMS stays below %.2f m up to %.2f m/s\n", o.rms_limit, speeds.back());
      else
        std::printf("first speed above %.2f m RMS: %.2f m/s\n", o.rms_limit, first_exceed);
    }
    if (!o.csv.empty() && speeds.size() == 1) std::printf("flight written to %s\n", o.csv.c_str());
  } catch (const std::exception& e) {
    std::cerr << "circle_experiment: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
