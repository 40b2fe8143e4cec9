// The VIO filter (estimation/vio_ekf.h): consistency and accuracy on a flight among fixed and perturbed
// gates seen by the beacon camera (frames a frame late), outliers, divergence, the rangefinder, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>
#include <random>

#include "estimation/state_estimator.h"
#include "flight.h"

using namespace dr;
using dr::test::Flight;

namespace {
const std::string kDir = std::string(DR_SOURCE_DIR) + "/config/";

VioEkfParams vioParams() {
  return StateEstimatorParams::fromYaml(YamlFile::load(kDir + "estimator.yaml"),
                                        YamlFile::load(kDir + "vehicle/flightgoggles.yaml"), "vio")
      .vio;
}
CameraIntrinsics camera() {
  return CameraIntrinsics::fromYaml(YamlFile::load(kDir + "vehicle/flightgoggles.yaml").child("camera"));
}

// A 2 m square gate at c facing the origin.
GateCorners square(const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = -c.normalized();
  Eigen::Vector3d u = n.cross(Eigen::Vector3d::UnitZ());
  if (u.norm() < 1e-3) u = Eigen::Vector3d::UnitX();
  u.normalize();
  const Eigen::Vector3d v = n.cross(u);
  return {c + u + v, c - u + v, c - u - v, c + u - v};
}

// Gates all around the flight (it turns every way, so the camera looks every way): every other one
// perturbed by up to 1 m and 4 deg, within a bound of 1.5 m and 5 deg.
struct Hall {
  std::vector<VioEkf::MapGate> map;
  std::vector<GateCorners> truth;
  explicit Hall(uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    int i = 0;
    for (double az = 0; az < 2 * M_PI - 1e-9; az += M_PI / 4)
      for (double el : {-0.5, 0.0, 0.6}) {
        const Eigen::Vector3d c(35 * std::cos(az) * std::cos(el), 35 * std::sin(az) * std::cos(el), 3 + 30 * std::sin(el));
        VioEkf::MapGate g{"G" + std::to_string(i), square(c), Eigen::Vector4d::Zero()};
        GateCorners t = g.corners;
        if (i++ % 2 == 1) {
          g.bound = Eigen::Vector4d(1.5, 1.5, 0.0, 5 * M_PI / 180);
          const Eigen::Vector3d d(u(rng), u(rng), 0.0);
          const double yaw = 4 * M_PI / 180 * u(rng);
          const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
          for (int k = 0; k < 4; ++k) t[k] = R * (g.corners[k] - c) + c + d;
        }
        map.push_back(g);
        truth.push_back(t);
      }
  }
  // The beacons seen from a pose, with pixel noise; `offset` displaces the camera (a wrong world).
  std::vector<MarkerPixel> view(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, std::mt19937_64* rng,
                                double noise = 0.5) const {
    std::normal_distribution<double> n(0.0, noise);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.toRotationMatrix();
    T.translation() = p;
    const Eigen::Isometry3d Twc = T * defaultBodyToCamera();
    std::vector<MarkerPixel> out;
    for (size_t i = 0; i < map.size(); ++i)
      for (MarkerPixel m : projectMarkers(camera(), Twc, map[i].name, truth[i], 0.5)) {
        m.px += Eigen::Vector2d(n(*rng), n(*rng));
        out.push_back(m);
      }
    return out;
  }
};

struct VioRun {
  double nees_per_dof = 0, rmse = 0, max_gate_error = 0, pixel_std = 0;
  long samples = 0;
  VioEkf::Stats stats;
  bool diverged = false;
};

// Flies `seconds` of the synthetic flight: IMU every step, a frame every 16th step delivered 16 steps
// later stamped with its render time. mislabel: that share of markers gets another gate's name; noise: px.
VioRun fly(double seconds, double mislabel = 0.0, uint64_t seed = 1, const VioEkfParams& params = vioParams(),
           double noise = 0.5) {
  Flight::Options o;
  o.seed = seed;
  Flight flight(o);
  Hall hall(seed);
  VioEkf f(params, camera(), defaultBodyToCamera(), hall.map);
  f.initialize(0.0, flight.sample().p, flight.sample().q, flight.sample().v);
  EXPECT_TRUE(f.onImu(1e-6, flight.sample().f_meas, flight.sample().w_meas));  // the sample held over the first step
  std::mt19937_64 rng(seed + 100);
  std::uniform_real_distribution<double> u(0, 1);
  std::deque<std::pair<double, std::vector<MarkerPixel>>> in_flight;
  VioRun r;
  double sq = 0;
  for (int step = 1; flight.sample().t < seconds; ++step) {
    flight.step();
    const auto& s = flight.sample();
    EXPECT_TRUE(f.onImu(s.t, s.f_meas, s.w_meas));  // held over the next step
    if (step % 16 == 0) {
      auto m = hall.view(s.p, s.q, &rng, noise);
      for (auto& k : m)
        if (u(rng) < mislabel) k.gate = hall.map[static_cast<size_t>(u(rng) * hall.map.size())].name;
      in_flight.emplace_back(s.t, m);
    }
    if (!in_flight.empty() && s.t >= in_flight.front().first + 16.0 / 960.0 - 1e-9) {
      f.onMarkers(in_flight.front().first, in_flight.front().second);
      in_flight.pop_front();
    }
    if (step % 16 == 0 && s.t > 2.0) {  // after the start transient
      Eigen::Matrix<double, 9, 1> e;
      e << s.p - f.position(), s.v - f.velocity(), logq(f.orientation().conjugate() * s.q);
      const Eigen::Matrix<double, 9, 9> P = f.droneCovariance().topLeftCorner<9, 9>();
      r.nees_per_dof += e.dot(P.ldlt().solve(e)) / 9.0;
      sq += e.head<3>().squaredNorm();
      ++r.samples;
    }
  }
  r.nees_per_dof /= r.samples;
  r.rmse = std::sqrt(sq / r.samples);
  for (size_t i = 0; i < hall.map.size(); ++i) {
    VioEkf::GateState g;
    EXPECT_TRUE(f.gate(hall.map[i].name, &g));
    if (g.accepted < 30) continue;
    for (int k = 0; k < 4; ++k) r.max_gate_error = std::max(r.max_gate_error, (g.corners[k] - hall.truth[i][k]).norm());
  }
  r.stats = f.stats();
  r.diverged = f.diverged();
  r.pixel_std = f.pixelStd();
  EXPECT_TRUE(f.position().allFinite() && f.covariance().allFinite());
  return r;
}
}  // namespace

TEST(Vio, ConsistentAndAccurateAmongFixedAndPerturbedGates) {
  const VioRun r = fly(12.0);
  std::printf("NEES/dof %.2f, position RMSE %.3f m, worst gate corner error %.3f m, %lu markers used\n",
              r.nees_per_dof, r.rmse, r.max_gate_error, static_cast<unsigned long>(r.stats.markers_used));
  EXPECT_FALSE(r.diverged);
  EXPECT_GT(r.stats.markers_used, 5000u);
  EXPECT_GT(r.nees_per_dof, 0.5);
  EXPECT_LT(r.nees_per_dof, 2.0);
  EXPECT_LT(r.rmse, 0.1);
  EXPECT_LT(r.max_gate_error, 0.15);  // perturbed by up to 1.4 m: found
}

// A noise-free camera (FlightGoggles'): the beacons' noise is estimated from the frames (~0 px), and the filter's
// model term (model_pixel_std) keeps what the markers count with at the filter's own error; with the estimate alone
// the pixels would count as exact.
TEST(Vio, ANoiseFreeCameraCountsWithTheModelTerm) {
  VioEkfParams p = vioParams();
  ASSERT_FALSE(p.pixel_noise_fixed);
  ASSERT_GT(p.model_pixel_std, 0.0);
  const VioRun r = fly(8.0, 0.0, 1, p, 0.0);
  p.model_pixel_std = 0.0;
  const VioRun alone = fly(8.0, 0.0, 1, p, 0.0);
  std::printf("noise-free camera: %.4f px counted (NEES/dof %.2f); the estimate alone %.2e px (NEES/dof %.2f)\n",
              r.pixel_std, r.nees_per_dof, alone.pixel_std, alone.nees_per_dof);
  EXPECT_FALSE(r.diverged);
  EXPECT_NEAR(r.pixel_std, vioParams().model_pixel_std, 0.05 * vioParams().model_pixel_std);
  EXPECT_LT(alone.pixel_std, 0.01);
  EXPECT_GT(r.nees_per_dof, 0.2);
  EXPECT_LT(r.nees_per_dof, 2.0);
}

// A gate metres off its prior, seen near: the iterated correction re-linearises the pixels at each step's
// estimate, so one view leaves the gate where it is, with a std that covers the error. One linear step from the
// prior (the filter before 2026-12-23) left it far off at a std of centimetres: AlphaPilot seed 134, VIO, Gate1
// 2.0 m off at 0.07 m, hit at 12 m/s.
TEST(Vio, AGateMetresOffItsPriorSeenNearIsFoundByOneView) {
  for (const Eigen::Vector3d off : {Eigen::Vector3d(0.0, 2.4, 1.0), Eigen::Vector3d(-2.0, -2.2, -0.8)}) {
    const Eigen::Vector3d nominal(7.0, 0.0, 0.0);
    VioEkf::MapGate g{"G", square(nominal), Eigen::Vector4d(3.0, 3.0, 1.5, 5 * M_PI / 180)};
    GateCorners truth;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(4 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (int k = 0; k < 4; ++k) truth[k] = R * (g.corners[k] - nominal) + nominal + off;
    VioEkf f(vioParams(), camera(), defaultBodyToCamera(), {g});
    const Eigen::Vector3d gravity_up(0, 0, vioParams().gravity);
    f.initialize(0.0, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
    Eigen::Isometry3d Twc = defaultBodyToCamera();  // the drone at the origin, level, facing +x
    const std::vector<MarkerPixel> markers = projectMarkers(camera(), Twc, "G", truth, 0.5);
    ASSERT_EQ(markers.size(), 4u);
    double t = 0.0;
    for (int step = 0; step < 16; ++step) ASSERT_TRUE(f.onImu(t += 1.0 / 960, gravity_up, Eigen::Vector3d::Zero()));
    ASSERT_TRUE(f.onMarkers(t, markers));
    VioEkf::GateState s;
    ASSERT_TRUE(f.gate("G", &s));
    double err = 0.0;
    for (int k = 0; k < 4; ++k) err = std::max(err, (s.corners[k] - truth[k]).norm());
    std::printf("gate %.1f m off its prior: after one view %.3f m off (corner), std %.3f m\n", off.norm(), err, s.std);
    EXPECT_LT(err, 0.1);
    EXPECT_LT(err, 3.0 * s.std + 0.02);
  }
}

// A gate drawn beyond its perturbation bound (the official AlphaPilot draw 17 of 2019-02 put Gate23 4.8 m off
// nominal against a bound of 2.5 m): no view passes the innovation test from its prior, so without the re-fit it is
// never found; after gate_reset_frames rejected views the four markers place it.
TEST(Vio, AGateBeyondItsBoundIsPlacedByAFourMarkerView) {
  const Eigen::Vector3d nominal(12.0, 0.0, 0.0), off(0.0, 3.5, 0.0);
  VioEkf::MapGate g{"G", square(nominal), Eigen::Vector4d(1.0, 1.0, 0.0, 5 * M_PI / 180)};
  GateCorners truth;
  for (int k = 0; k < 4; ++k) truth[k] = g.corners[k] + off;
  const std::vector<MarkerPixel> markers = projectMarkers(camera(), defaultBodyToCamera(), "G", truth, 0.5);
  ASSERT_EQ(markers.size(), 4u);
  auto run = [&](double radius, int frames, VioEkf::GateState* s) {
    VioEkfParams p = vioParams();
    p.gate_refit_radius = radius;
    VioEkf f(p, camera(), defaultBodyToCamera(), {g});
    f.initialize(0.0, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
    double t = 0.0;
    for (int frame = 0; frame < frames; ++frame) {
      for (int step = 0; step < 16; ++step)
        EXPECT_TRUE(f.onImu(t += 1.0 / 960, Eigen::Vector3d(0, 0, p.gravity), Eigen::Vector3d::Zero()));
      f.onMarkers(t, markers);
    }
    EXPECT_TRUE(f.gate("G", s));
    double err = 0.0;
    for (int k = 0; k < 4; ++k) err = std::max(err, (s->corners[k] - truth[k]).norm());
    return err;
  };
  const int frames = vioParams().gate_reset_frames + 5;
  ASSERT_GT(vioParams().gate_refit_radius, off.norm());
  VioEkf::GateState never, placed;
  const double never_err = run(0.0, frames, &never), placed_err = run(vioParams().gate_refit_radius, frames, &placed);
  std::printf("gate %.1f m off nominal (bound 1 m), %d views: without the re-fit %u used, %.2f m off; with it %u used, "
              "%.3f m off, std %.3f m\n", off.norm(), frames, never.accepted, never_err, placed.accepted, placed_err,
              placed.std);
  EXPECT_EQ(never.accepted, 0u);
  EXPECT_GT(never_err, 3.0);
  EXPECT_GE(placed.accepted, 3u);
  EXPECT_LT(placed_err, 0.1);
  // Beyond the radius it is not placed: a view that far from the map is more likely another object's.
  VioEkf::GateState far;
  EXPECT_GT(run(0.5 * off.norm(), frames, &far), 3.0);
  EXPECT_EQ(far.accepted, 0u);
}

TEST(Vio, MislabelledMarkersAreGatedOut) {
  const VioRun clean = fly(8.0), bad = fly(8.0, 0.1);
  std::printf("10 %% mislabelled: RMSE %.3f m (clean %.3f), gate error %.3f m, %lu markers rejected\n", bad.rmse,
              clean.rmse, bad.max_gate_error, static_cast<unsigned long>(bad.stats.markers_rejected));
  EXPECT_FALSE(bad.diverged);
  EXPECT_GT(bad.stats.markers_rejected + bad.stats.markers_ignored, clean.stats.markers_rejected + clean.stats.markers_ignored + 100);
  EXPECT_LT(bad.rmse, 2.0 * clean.rmse + 0.02);
  EXPECT_LT(bad.max_gate_error, 0.3);
}

TEST(Vio, SaysItDivergedWhenEveryViewDisagreesAndTheRacerStopsTrustingIt) {
  Flight flight(Flight::Options{});
  Hall hall(3);
  StateEstimatorParams p = StateEstimatorParams::fromYaml(YamlFile::load(kDir + "estimator.yaml"),
                                                          YamlFile::load(kDir + "vehicle/flightgoggles.yaml"), "vio");
  StateEstimator est(p);
  est.startVio(camera(), defaultBodyToCamera(), hall.map, 0.0, flight.sample().p, flight.sample().q, flight.sample().v);
  std::mt19937_64 rng(1);
  VehicleState s;
  int frames = 0;
  for (int step = 1; step < 960 * 3; ++step) {
    flight.step();
    est.onImu(flight.sample().t, flight.sample().f_meas, flight.sample().w_meas);
    if (step % 16 == 0) {  // the world seen from 4 m beside the truth: no gate agrees
      est.onMarkers(flight.sample().t, hall.view(flight.sample().p + Eigen::Vector3d(0, 4, 0), flight.sample().q, &rng));
      ++frames;
    }
    if (frames < 5) {
      EXPECT_TRUE(est.state(&s)) << est.reason();
    }
  }
  ASSERT_TRUE(est.vio()->diverged());
  EXPECT_FALSE(est.state(&s));
  EXPECT_NE(est.reason().find("VIO diverged"), std::string::npos) << est.reason();
}

TEST(Vio, RangefinderCorrectsTheHeightAndRejectsAGateBar) {
  VioEkfParams p = vioParams();
  p.init_position_std = 0.5;
  VioEkf f(p, camera(), defaultBodyToCamera(), {});
  const Eigen::Vector3d truth(0, 0, 3);
  f.initialize(0.0, truth + Eigen::Vector3d(0, 0, 0.4), Eigen::Quaterniond::Identity());
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0, 1);
  const double dt = 1.0 / 960, sr = std::sqrt(p.range_variance);
  for (int k = 1; k <= 960 * 2; ++k) {  // hover: the accelerometer reads g up
    f.onImu(k * dt, Eigen::Vector3d(0, 0, p.gravity) + 0.07 * Eigen::Vector3d(n(rng), n(rng), n(rng)),
            0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    if (k % 16 == 0) {
      EXPECT_TRUE(f.onRange(k * dt, truth.z() + sr * n(rng)));
    }
  }
  EXPECT_NEAR(f.position().z(), truth.z(), 0.05);
  std::string why;
  EXPECT_FALSE(f.onRange(2.0, truth.z() - 2.0, &why));  // the ray stopped on a bar 2 m below
  EXPECT_NE(why.find("Mahalanobis"), std::string::npos) << why;
  EXPECT_FALSE(f.onRange(2.0, std::numeric_limits<double>::infinity()));  // nothing in range: no information
  EXPECT_NEAR(f.position().z(), truth.z(), 0.05);
}

TEST(Vio, BadInputIsDroppedAndTheStateStaysFinite) {
  Hall hall(4);
  VioEkf f(vioParams(), camera(), defaultBodyToCamera(), hall.map);
  std::string why;
  EXPECT_FALSE(f.onImu(0.001, Eigen::Vector3d(0, 0, 9.81), Eigen::Vector3d::Zero(), &why));  // not started
  f.initialize(0.0, Eigen::Vector3d(0, 0, 3), Eigen::Quaterniond::Identity());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(f.onImu(0.001, Eigen::Vector3d(nan, 0, 9.81), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(f.onImu(0.001, Eigen::Vector3d(0, 0, 1e6), Eigen::Vector3d::Zero()));
  EXPECT_TRUE(f.onImu(0.001, Eigen::Vector3d(0, 0, 9.81), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(f.onImu(0.001, Eigen::Vector3d(0, 0, 9.81), Eigen::Vector3d::Zero()));  // not newer
  EXPECT_FALSE(f.onRange(0.001, nan));
  EXPECT_FALSE(f.onMarkers(nan, {}));
  const std::vector<MarkerPixel> junk{{"G1", 1, Eigen::Vector2d(nan, 3)}, {"G1", 9, Eigen::Vector2d(10, 10)},
                                      {"NoSuchGate", 1, Eigen::Vector2d(10, 10)}, {"G2", 2, Eigen::Vector2d(1, 1)},
                                      {"G2", 2, Eigen::Vector2d(900, 700)}};
  EXPECT_FALSE(f.onMarkers(0.001, junk));
  EXPECT_EQ(f.stats().markers_ignored, 5u);  // non-finite, bad id, unknown gate, a duplicated id (both copies)
  EXPECT_TRUE(f.position().allFinite() && f.covariance().allFinite());
  EXPECT_NEAR(f.position().z(), 3.0, 1e-3);
  EXPECT_FALSE(f.diverged());
}
