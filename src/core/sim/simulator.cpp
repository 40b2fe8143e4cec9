#include "sim/simulator.h"

namespace dr {

SimParams SimParams::fromYaml(const YamlFile& file) {
  SimParams p;
  p.vehicle = VehicleParams::fromYaml(file);
  p.camera = CameraParams::fromYaml(file);
  p.frames = GateFrameParams::fromYaml(file);
  const YamlFile r = file.child("rangefinder");
  p.range_variance = r.getDouble("variance", 0.0, 100.0);
  p.range_max = r.getDouble("max_range", 1e-3, 1e4);
  p.range_rate = r.getDouble("rate", 1e-3, 1e5);
  p.rangefinder_sees_gates = r.getBool("sees_gates", p.rangefinder_sees_gates);
  const YamlFile imu = file.child("imu");
  p.imu_rate = imu.getDouble("rate", 1e-3, 1e6);
  if (std::abs(p.imu_rate * p.vehicle.dt - 1.0) > 1e-6)
    imu.fail("rate", "value " + std::to_string(p.imu_rate) + " Hz is not one sample per integration step (1 / " +
                         std::to_string(p.vehicle.dt) + " s)");
  for (double rate : {p.camera.rate, p.range_rate}) {
    const double n = 1.0 / (rate * p.vehicle.dt);
    if (std::abs(n - std::round(n)) > 1e-6)
      file.fail(rate == p.camera.rate ? "camera.rate" : "rangefinder.rate",
                "value " + std::to_string(rate) + " Hz is not the step rate divided by an integer");
  }
  const double latency_steps = p.camera.latency / p.vehicle.dt;
  if (std::abs(latency_steps - std::round(latency_steps)) > 1e-6)
    file.fail("camera.latency", "value " + std::to_string(p.camera.latency) + " s is not a whole number of steps (" +
                                    std::to_string(p.vehicle.dt) + " s)");
  if (p.camera.rate != p.range_rate)
    file.fail("rangefinder.rate", "must equal camera.rate (both fire on the same steps)");
  return p;
}

namespace {
uint64_t mixSeed(uint64_t seed, uint64_t stream) {  // splitmix64 of (seed, stream)
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
}  // namespace

Simulator::Simulator(const SimParams& params, const Course& course, uint64_t seed)
    : params_(params),
      course_(course),
      quad_(params.vehicle, mixSeed(seed, 0)),
      frames_(course.trueGates(), params.frames),
      camera_(params.camera, course.trueGates(), &frames_, mixSeed(seed, 1)),
      referee_(course),
      rng_(mixSeed(seed, 2)),
      decimation_(static_cast<int>(std::lround(1.0 / (params.camera.rate * params.vehicle.dt)))),
      latency_steps_(std::lround(params.camera.latency / params.vehicle.dt)) {
  quad_.reset(course.initPosition(), course.initOrientation(), 0.0);
}

bool Simulator::setCommand(const RateThrustCommand& cmd) {
  if (quad_.setCommand(cmd)) return true;
  ++invalid_commands_;
  return false;
}

void Simulator::interrupt() { referee_.interrupt(time()); }

Simulator::StepOutput Simulator::step() {
  StepOutput out;
  const bool racing = !referee_.finished();
  if (!racing && !go_on_) {
    out.finished = true;
    return out;
  }
  quad_.step();
  ++steps_;
  const Quadrotor::State& s = quad_.state();
  const double t = quad_.time();
  if (quad_.armed()) {
    if (!referee_.started()) referee_.start(quad_.armTime());
    const int contact = frames_.sphereContact(s.p, params_.vehicle.collider_radius);
    const std::string hit = contact == GateFrames::kNone ? "" : contact == GateFrames::kGround ? "ground" : frames_.gateNames()[contact];
    out.collision = !hit.empty();
    if (racing && out.collision) referee_.collision(t, hit);
    else if (racing) referee_.update(t, s.p, s.v);
    else if (after_finish_.empty()) after_finish_ = hit;
    // IMU: the vehicle's sample of this step (the rate loop reads its gyro at the next step), once armed.
    out.imu = true;
    out.imu_sample = quad_.imu();
  }
  if (steps_ % decimation_ == 0) {
    if (params_.camera_enabled) frames_in_flight_.push_back({steps_ + latency_steps_, t, camera_.observe(s.p, s.q)});
    out.range = true;
    const Eigen::Vector3d down = -(s.q * Eigen::Vector3d::UnitZ());
    double r = frames_.raycast(s.p, down, params_.range_max, params_.rangefinder_sees_gates);
    if (std::isfinite(r)) r = std::max(0.0, r + std::sqrt(params_.range_variance) * normal_(rng_));
    out.range_value = r;
  }
  // Beacon frames arrive latency after their render, stamped with the render time (one per output).
  if (!frames_in_flight_.empty() && frames_in_flight_.front().deliver_step <= steps_) {
    out.camera = true;
    out.camera_stamp = frames_in_flight_.front().stamp;
    out.markers = std::move(frames_in_flight_.front().markers);
    frames_in_flight_.pop_front();
  }
  out.finished = referee_.finished();
  return out;
}

}  // namespace dr
