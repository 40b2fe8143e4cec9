// Time per control step of each controller (state + reference -> rate/thrust command),
// with and without the feed-forward terms, and of the limits alone.
//   bench_control [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "control/controller.h"

using namespace dr;

namespace {

struct Inputs {
  std::vector<VehicleState> states;
  std::vector<FlatReference> refs;
};

// A pool of varied, realistic inputs (tilted attitudes, errors of a few dm, racing speeds).
const Inputs& inputs() {
  static Inputs in = [] {
    Inputs r;
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < 1024; ++i) {
      VehicleState s;
      s.p = Eigen::Vector3d(n(rng), n(rng), 5 + n(rng));
      s.v = 5 * Eigen::Vector3d(n(rng), n(rng), 0.2 * n(rng));
      s.q = Eigen::Quaterniond(1, 0.2 * n(rng), 0.2 * n(rng), n(rng)).normalized();
      s.w = Eigen::Vector3d(n(rng), n(rng), n(rng));
      FlatReference f;
      f.p = s.p + 0.2 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      f.v = s.v + 0.3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      f.a = 5 * Eigen::Vector3d(n(rng), n(rng), 0.2 * n(rng));
      f.j = 10 * Eigen::Vector3d(n(rng), n(rng), n(rng));
      f.yaw = n(rng);
      f.yaw_rate = n(rng);
      r.states.push_back(s);
      r.refs.push_back(f);
    }
    return r;
  }();
  return in;
}

YamlFile config(const std::string& name) { return YamlFile::load(repositoryRoot() + "/config/" + name); }

void run(benchmark::State& st, const std::string& kind, bool ff, bool drag) {
  const YamlFile vehicle = config("vehicle/flightgoggles.yaml"), controller = config("controller.yaml");
  auto c = makeController(kind, controller, ControlLimits::fromYaml(vehicle, controller), {ff, drag});
  const Inputs& in = inputs();
  size_t i = 0;
  for (auto _ : st) {
    RateThrustCommand cmd = c->compute(in.states[i], in.refs[i]);
    benchmark::DoNotOptimize(cmd);
    i = (i + 1) & 1023;
  }
}

void BM_SmallAngle(benchmark::State& st) { run(st, "small_angle", false, false); }
void BM_SmallAngleFeedforward(benchmark::State& st) { run(st, "small_angle", true, true); }
void BM_Geometric(benchmark::State& st) { run(st, "geometric", false, false); }
void BM_GeometricFeedforward(benchmark::State& st) { run(st, "geometric", true, false); }
void BM_GeometricFeedforwardDrag(benchmark::State& st) { run(st, "geometric", true, true); }

void BM_ApplyLimits(benchmark::State& st) {
  const ControlLimits l = ControlLimits::fromYaml(config("vehicle/flightgoggles.yaml"), config("controller.yaml"));
  RateThrustCommand c{0.0, {3, -20, 1}, 40};
  for (auto _ : st) {
    benchmark::DoNotOptimize(c);
    RateThrustCommand o = applyLimits(c, l);
    benchmark::DoNotOptimize(o);
  }
}

}  // namespace

BENCHMARK(BM_SmallAngle);
BENCHMARK(BM_SmallAngleFeedforward);
BENCHMARK(BM_Geometric);
BENCHMARK(BM_GeometricFeedforward);
BENCHMARK(BM_GeometricFeedforwardDrag);
BENCHMARK(BM_ApplyLimits);
BENCHMARK_MAIN();
