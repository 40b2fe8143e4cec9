// Perception and estimation speed: one beacon message (the reprojection filter, or PnP + trust ball + Kalman
// gain) with 3 gates in view, one gate's PnP with and without the LM refinement, one EKF IMU step, one EKF pose
// update with the 20 ms latency (re-propagation over the buffered steps), one pose-differencing step.
//   bench_perception [--root=REPO] [--benchmark_filter=...]   (REPO: the repository root holding
//   config/; default $DR_ROOT, else the source tree it was built from)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "estimation/state_estimator.h"
#include "perception/gate_perception.h"

namespace {

std::string kRoot = ".";

dr::CameraIntrinsics camera() {
  return dr::CameraIntrinsics::fromYaml(
      dr::YamlFile::load(kRoot + "/config/vehicle/flightgoggles.yaml").child("camera"));
}
dr::GatePerceptionParams perceptionParams() {
  return dr::GatePerceptionParams::fromYaml(dr::YamlFile::load(kRoot + "/config/perception.yaml"));
}

// Three 1.8 x 1.85 m gates ahead of a vehicle at the origin facing +x, at 8, 12 and 16 m.
struct Scene {
  std::map<std::string, dr::GateCorners> gates;
  std::vector<std::string> names{"GateA", "GateB", "GateC"};
  std::vector<dr::MarkerPixel> markers;
  Eigen::Vector3d p = Eigen::Vector3d(0, 0, 2);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Isometry3d T = Eigen::Translation3d(p) * dr::defaultBodyToCamera();  // world from camera
  Scene() {
    const double d[3] = {8, 12, 16}, y[3] = {-2.5, 0.5, 3.0};
    std::mt19937 rng(1);
    std::normal_distribution<double> n01;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d c(d[i], y[i], 2.0);
      dr::GateCorners g = {c + Eigen::Vector3d(0, 0.9, 0.925), c + Eigen::Vector3d(0, -0.9, 0.925),
                           c + Eigen::Vector3d(0, 0.9, -0.925), c + Eigen::Vector3d(0, -0.9, -0.925)};
      gates[names[i]] = g;
      for (auto m : dr::projectMarkers(camera(), T, names[i], g)) {
        m.px += Eigen::Vector2d(n01(rng), n01(rng));  // 1 px noise
        markers.push_back(m);
      }
    }
  }
};

// Arg 0: the default filter (reprojection EKF on the pixels) with the EKF's pose covariance (0.02 m, 0.2 deg);
// 1: PnP + trust ball + Kalman gain; 2: reprojection without a pose covariance.
void BM_BeaconMessage3Gates(benchmark::State& state) {
  Scene s;
  auto p = perceptionParams();
  if (state.range(0) == 1) p.filter = dr::GatePerceptionParams::Filter::Kalman;
  state.SetLabel(state.range(0) == 1 ? "pnp+kalman" : state.range(0) == 2 ? "reprojection, no pose covariance"
                                                                          : "reprojection");
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
  if (state.range(0) == 0) cov.diagonal() << 4e-4, 4e-4, 4e-4, 1.2e-5, 1.2e-5, 1.2e-5;
  dr::GatePerception gp(p, camera(), dr::defaultBodyToCamera(), s.gates, s.names);
  double t = 0;
  for (auto _ : state) {
    gp.update(t += 1.0 / 60, s.markers, s.p, s.q, cov);
    benchmark::DoNotOptimize(gp.estimates().data());
  }
  state.counters["accepted"] = gp.estimates()[0].accepted + gp.estimates()[1].accepted + gp.estimates()[2].accepted;
  state.counters["markers"] = static_cast<double>(s.markers.size());
}
BENCHMARK(BM_BeaconMessage3Gates)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_PnPOneGate(benchmark::State& state) {
  Scene s;
  auto p = perceptionParams();
  p.refine = state.range(0) != 0;
  dr::GatePerception gp(p, camera(), dr::defaultBodyToCamera(), s.gates, s.names);
  std::vector<dr::MarkerPixel> one(s.markers.begin(), s.markers.begin() + 4);
  dr::GateMeasurement z;
  for (auto _ : state) benchmark::DoNotOptimize(gp.measure(one[0].gate, one, s.T, &z));
}
BENCHMARK(BM_PnPOneGate)->Arg(0)->Arg(1)->ArgName("refine")->Unit(benchmark::kMicrosecond);

dr::StateEstimatorParams estimatorParams(const std::string& mode) {
  return dr::StateEstimatorParams::fromYaml(dr::YamlFile::load(kRoot + "/config/estimator.yaml"),
                                            dr::YamlFile::load(kRoot + "/config/vehicle/flightgoggles.yaml"), mode);
}

void BM_EkfImuStep(benchmark::State& state) {
  dr::StateEstimator est(estimatorParams("ekf"));
  est.onPose(0.0, {0, 0, 2}, Eigen::Quaterniond::Identity());
  double t = 0;
  const Eigen::Vector3d f(0.1, -0.2, 9.81), w(0.1, 0.2, -0.3);
  for (auto _ : state) benchmark::DoNotOptimize(est.onImu(t += 1.0 / 960, f, w));
}
BENCHMARK(BM_EkfImuStep);

// A pose 20 ms old: correct the buffered state and re-propagate ~19 IMU steps.
void BM_EkfDelayedPoseUpdate(benchmark::State& state) {
  dr::StateEstimator est(estimatorParams("ekf"));
  est.onPose(0.0, {0, 0, 2}, Eigen::Quaterniond::Identity());
  double t = 0, tp = 0;
  const Eigen::Vector3d f(0.1, -0.2, 9.81), w(0.1, 0.2, -0.3);
  for (int k = 0; k < 960; ++k) est.onImu(t += 1.0 / 960, f, w);
  tp = t - 0.02;
  for (auto _ : state) {
    state.PauseTiming();
    est.onImu(t += 1.0 / 960, f, w);
    state.ResumeTiming();
    benchmark::DoNotOptimize(est.onPose(tp += 1.0 / 960, {0, 0, 2}, Eigen::Quaterniond::Identity()));
  }
}
BENCHMARK(BM_EkfDelayedPoseUpdate)->Unit(benchmark::kMicrosecond);

const Eigen::Vector3d kHoverAccel(0.0, 0.0, 9.81), kNoRate(0, 0, 0);  // IMU at hover

// VIO over 13 perturbed gates (the AlphaPilot hall has 13 with a bound: a 67-state filter): the scene's
// three ahead and ten more out of view; then 1 s of hover IMU (the buffer full), *t its last time.
dr::StateEstimator startedVio(const Scene& s, double* t) {
  dr::StateEstimator est(estimatorParams("vio"));
  std::vector<dr::VioEkf::MapGate> map;
  for (const auto& [name, c] : s.gates) map.push_back({name, c, Eigen::Vector4d(1, 1, 0, 0.09)});
  for (int i = 0; i < 10; ++i) {
    dr::GateCorners c = s.gates.begin()->second;
    for (auto& p : c) p.x() -= 40 + 3 * i;
    map.push_back({"Behind" + std::to_string(i), c, Eigen::Vector4d(2.5, 2.5, 0, 0.09)});
  }
  est.startVio(camera(), dr::defaultBodyToCamera(), map, 0.0, s.p, s.q);
  for (int k = 0; k < 960; ++k) est.onImu(*t += 1.0 / 960, kHoverAccel, kNoRate);
  return est;
}

void BM_VioImuStep(benchmark::State& state) {
  Scene s;
  double t = 0;
  dr::StateEstimator est = startedVio(s, &t);
  for (auto _ : state) benchmark::DoNotOptimize(est.onImu(t += 1.0 / 960, kHoverAccel, kNoRate));
  state.counters["states"] = est.vio()->dimension();
}
BENCHMARK(BM_VioImuStep)->Unit(benchmark::kMicrosecond);

// A beacon frame rendered 16 steps ago (3 gates, 12 markers): correct that step, propagate 16 again.
void BM_VioBeaconFrame(benchmark::State& state) {
  Scene s;
  double t = 0;
  dr::StateEstimator est = startedVio(s, &t);
  for (auto _ : state) {
    state.PauseTiming();
    for (int k = 0; k < 16; ++k) est.onImu(t += 1.0 / 960, kHoverAccel, kNoRate);
    state.ResumeTiming();
    benchmark::DoNotOptimize(est.onMarkers(t - 16.0 / 960, s.markers));
  }
}
BENCHMARK(BM_VioBeaconFrame)->Unit(benchmark::kMicrosecond);

void BM_PoseDifferencingStep(benchmark::State& state) {
  dr::StateEstimator est(estimatorParams("pose_differencing"));
  double t = 0;
  dr::VehicleState s;
  for (auto _ : state) {
    t += 1.0 / 960;
    est.onPose(t, {t, 0, 2}, Eigen::Quaterniond::Identity());
    est.onImu(t, {0, 0, 9.81}, {0, 0, 0});
    benchmark::DoNotOptimize(est.state(&s));
  }
}
BENCHMARK(BM_PoseDifferencingStep);

}  // namespace

int main(int argc, char** argv) {
  kRoot = dr::repositoryRoot();
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strncmp(argv[i], "--root=", 7) == 0) kRoot = argv[i] + 7;
    else args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  try {
    perceptionParams();
    estimatorParams("ekf");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_perception: %s (pass --root=REPO)\n", e.what());
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
