// Simulator speed: simulated seconds per wall second for the vehicle alone (Quadrotor, Euler and
// RK4), and for the full Simulator (collision, referee, IMU, rangefinder) with the IR camera over
// every gate of the course with occlusion, hovering at its start pose (AlphaPilot: Gate10 in view).
//   bench_sim [--root=REPO] [--course=FILE] [--benchmark_filter=...]   (REPO: the repository root holding
//   config/; default $DR_ROOT, else the source tree it was built from; FILE: a course file, default
//   config/courses/alphapilot_final.yaml)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>

#include "sim/simulator.h"

namespace {

std::string kRoot = ".", kCourse;

dr::SimParams simParams() {
  return dr::SimParams::fromYaml(dr::YamlFile::load(kRoot + "/config/vehicle/flightgoggles.yaml"));
}

dr::Course course() {
  dr::Course c = dr::Course::loadFile(kCourse.empty() ? kRoot + "/config/courses/alphapilot_final.yaml" : kCourse);
  c.setTrueFromSeed(1);
  return c;
}

dr::RateThrustCommand command(double thrust, double t) {
  return {0.0, Eigen::Vector3d(0.3 * std::sin(2 * t), 0.3 * std::cos(2 * t), 0.1), thrust};
}

void BM_Quadrotor(benchmark::State& state) {
  dr::VehicleParams p = simParams().vehicle;
  p.integrator = state.range(0) ? dr::VehicleParams::Integrator::RK4 : dr::VehicleParams::Integrator::Euler;
  dr::Quadrotor quad(p, 1);
  auto restart = [&] {
    quad.reset(Eigen::Vector3d(0, 0, 100), Eigen::Quaterniond::Identity());
    while (quad.time() < p.reset_timeout) quad.step();
    quad.setCommand(command(p.min_arming_thrust, 0));
  };
  restart();
  long steps = 0;
  for (auto _ : state) {
    if (steps % 16 == 0) quad.setCommand(command(p.hoverThrust(), quad.time()));  // a 60 Hz controller
    quad.step();
    ++steps;
    if (steps % 96000 == 0) restart();
  }
  if (!quad.armed()) state.SkipWithError("not armed");
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(static_cast<double>(steps) * p.dt, benchmark::Counter::kIsRate);
  state.SetLabel(state.range(0) ? "rk4" : "euler");
}
BENCHMARK(BM_Quadrotor)->Arg(0)->Arg(1);

void BM_Simulator(benchmark::State& state) {
  dr::SimParams p = simParams();
  p.camera_enabled = state.range(0) != 0;
  const dr::Course c = course();
  auto make = [&] {
    auto sim = std::make_unique<dr::Simulator>(p, c, 1);
    while (sim->time() < p.vehicle.reset_timeout) sim->step();
    sim->setCommand(command(p.vehicle.min_arming_thrust, 0));
    return sim;
  };
  auto sim = make();
  long steps = 0, markers = 0, frames = 0;
  for (auto _ : state) {
    if (steps % 16 == 0) sim->setCommand(command(p.vehicle.hoverThrust(), sim->time()));
    const auto out = sim->step();
    if (out.camera) {
      markers += out.markers.size();
      ++frames;
    }
    ++steps;
    if (out.finished || steps % 9600 == 0) sim = make();  // stay near the start (Gate10 in view)
  }
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(static_cast<double>(steps) * p.vehicle.dt, benchmark::Counter::kIsRate);
  state.counters["markers_per_frame"] = frames ? static_cast<double>(markers) / frames : 0.0;
  state.SetLabel(p.camera_enabled ? "camera on (" + std::to_string(c.nominalGates().size()) + " gates, occlusion)"
                                  : std::string("camera off"));
}
BENCHMARK(BM_Simulator)->Arg(0)->Arg(1);

// One camera frame alone, from poses along the course facing each race gate.
void BM_CameraFrame(benchmark::State& state) {
  const dr::SimParams p = simParams();
  const dr::Course c = course();
  const dr::GateFrames frames(c.trueGates(), p.frames);
  dr::IRCamera cam(p.camera, c.trueGates(), &frames, 1);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Quaterniond>> poses;
  for (const dr::Gate& g : c.trueRaceGates()) {
    const Eigen::Vector3d pos = g.center() + 5.0 * g.normal();
    const double yaw = std::atan2(-g.normal().y(), -g.normal().x());
    poses.push_back({pos, Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()))});
  }
  size_t i = 0, markers = 0;
  for (auto _ : state) {
    const auto& [pos, q] = poses[i++ % poses.size()];
    const auto obs = cam.observe(pos, q);
    markers += obs.size();
    benchmark::DoNotOptimize(obs.data());
  }
  state.counters["markers_per_frame"] = static_cast<double>(markers) / i;
}
BENCHMARK(BM_CameraFrame);

}  // namespace

int main(int argc, char** argv) {
  kRoot = dr::repositoryRoot();
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--root=", 7) == 0) kRoot = argv[i] + 7;
    else if (std::strncmp(argv[i], "--course=", 9) == 0) kCourse = argv[i] + 9;
    else args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  try {
    simParams();
    course();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_sim: %s (pass --root=REPO)\n", e.what());
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
