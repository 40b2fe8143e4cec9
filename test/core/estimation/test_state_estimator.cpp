// State estimation: pose differencing (thesis), EKF consistency (NEES), staleness, the pose sensor.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "estimation/state_estimator.h"
#include "flight.h"
#include "sim/pose_sensor.h"

using namespace dr;
using dr::test::Flight;

namespace {
const std::string kDir = std::string(DR_SOURCE_DIR) + "/config/";
YamlFile estimatorYaml() { return YamlFile::load(kDir + "estimator.yaml"); }
YamlFile vehicleYaml() { return YamlFile::load(kDir + "vehicle/flightgoggles.yaml"); }
StateEstimatorParams params(const std::string& mode) {
  return StateEstimatorParams::fromYaml(estimatorYaml(), vehicleYaml(), mode);
}
PoseSensor::Params sensorParams() { return PoseSensor::Params::fromYaml(estimatorYaml().child("pose_sensor")); }

struct EkfRun {
  double nees_mean = 0;            // over all checked steps, per run
  std::vector<double> nees;        // at each check time
  double position_rmse = 0, velocity_rmse = 0, attitude_rmse = 0;
};

// One seeded EKF run on the synthetic flight with the noisy delayed pose sensor.
// velocity_q < 0: the estimator file's velocity_process_noise; kick_in_accel: FlightGoggles' accelerometer.
EkfRun runEkf(uint64_t seed, double duration, bool compensate, const std::vector<double>& check_times,
              double velocity_q = -1, bool kick_in_accel = true) {
  auto p = params("ekf");
  p.ekf.compensate_latency = compensate;
  if (velocity_q >= 0) p.ekf.linear_process_noise = velocity_q;
  std::mt19937_64 rng(seed * 7919);
  std::normal_distribution<double> n01;
  Flight::Options fo;
  fo.seed = seed;
  fo.kick_in_accel = kick_in_accel;
  // Biases drawn from the filter's prior, so that the prior is honest.
  for (int i = 0; i < 3; ++i) {
    fo.accel_bias(i) = p.ekf.init_accel_bias_std * n01(rng);
    fo.gyro_bias(i) = p.ekf.init_gyro_bias_std * n01(rng);
  }
  Flight flight(fo);
  PoseSensor sensor(sensorParams(), seed + 100);
  StateEstimator est(p);
  // Start: the first pose initialises the filter with v = 0 +- init_velocity_std; start from rest.
  EkfRun out;
  size_t next_check = 0;
  double se_p = 0, se_v = 0, se_q = 0;
  int count = 0;
  const int steps = static_cast<int>(duration / fo.dt);
  for (int k = 0; k < steps; ++k) {
    const auto& s = flight.sample();
    sensor.push(s.t, s.p, s.q);
    for (const auto& m : sensor.poll(s.t)) est.onPose(m.t, m.p, m.q, m.covariance);
    est.onImu(s.t, s.f_meas, s.w_meas);
    VehicleState e;
    if (est.state(&e) && s.t > 1.0) {
      Eigen::Matrix<double, 15, 1> err;
      const auto& x = est.ekf().current();
      err.segment<3>(0) = s.p - x.p;
      err.segment<3>(3) = s.v - x.v;
      err.segment<3>(6) = logq(x.q.conjugate() * s.q);
      err.segment<3>(9) = fo.accel_bias - x.ba;
      err.segment<3>(12) = fo.gyro_bias - x.bg;
      const double nees = err.dot(x.P.ldlt().solve(err));
      out.nees_mean += nees;
      se_p += err.segment<3>(0).squaredNorm();
      se_v += err.segment<3>(3).squaredNorm();
      se_q += err.segment<3>(6).squaredNorm();
      ++count;
      if (next_check < check_times.size() && s.t >= check_times[next_check]) {
        out.nees.push_back(nees);
        ++next_check;
      }
    }
    flight.step();
  }
  out.nees_mean /= count;
  out.position_rmse = std::sqrt(se_p / count);
  out.velocity_rmse = std::sqrt(se_v / count);
  out.attitude_rmse = std::sqrt(se_q / count);
  return out;
}
}  // namespace

TEST(Config, LoadsBothModesAndNamesBadKeys) {
  EXPECT_EQ(params("ekf").mode, StateEstimatorParams::Mode::Ekf);
  EXPECT_EQ(params("pose_differencing").mode, StateEstimatorParams::Mode::PoseDifferencing);
  EXPECT_DOUBLE_EQ(params("ekf").ekf.accel_variance, 0.005);  // from the vehicle file
  EXPECT_DOUBLE_EQ(params("ekf").ekf.linear_process_noise, 0.0);  // the accelerometer sees the kick
  try {
    StateEstimatorParams::fromYaml(estimatorYaml(), vehicleYaml(), "kalman");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("kalman"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mode"), std::string::npos) << e.what();
  }
  std::string text = YAML::Dump(YAML::LoadFile(kDir + "estimator.yaml"));
  text.replace(text.find("stale_timeout: 0.1"), 18, "stale_timeout: -1");
  EXPECT_THROW(StateEstimatorParams::fromYaml(YamlFile::fromString(text, "e.yaml"), vehicleYaml()), ConfigError);
}

// Mode 1 on a 13 m/s, 1.2 g flight, ground-truth pose at 960 Hz: velocity error < 0.05 m/s
// (alpha-beta lag under acceleration), body rates = gyro.
TEST(PoseDifferencing, VelocityErrorOnSmoothFlight) {
  Flight::Options fo;
  fo.linear_process_noise = 0.0;
  Flight flight(fo);
  StateEstimator est(params("pose_differencing"));
  double max_err = 0, sum_sq = 0;
  int n = 0;
  for (int k = 0; k < 960 * 10; ++k) {
    const auto& s = flight.sample();
    est.onPose(s.t, s.p, s.q);
    est.onImu(s.t, s.f_meas, s.w_meas);
    VehicleState e;
    ASSERT_TRUE(est.state(&e)) << est.reason();
    if (s.t > 0.1) {
      const double err = (e.v - s.v).norm();
      max_err = std::max(max_err, err);
      sum_sq += err * err;
      ++n;
      EXPECT_TRUE(e.w.isApprox(s.w_meas));
      EXPECT_LT((e.p - s.p).norm(), 1e-3);
    }
    flight.step();
  }
  RecordProperty("velocity_rmse", std::to_string(std::sqrt(sum_sq / n)));
  EXPECT_LT(max_err, 0.05);
  EXPECT_LT(std::sqrt(sum_sq / n), 0.03);
}

// Realtime: the IMU leads the pose by a few steps (tf and the IMU arrive apart). The state at the IMU's time is
// the pose turned by the gyro over the lead, not the pose's attitude held (perception takes it as exact).
TEST(PoseDifferencing, AttitudeCarriedOverTheImuLead) {
  Flight::Options fo;
  fo.linear_process_noise = 0.0;
  fo.gyro_variance = 0.0;  // the rate within the lead is all that is left
  Flight flight(fo);
  StateEstimator est(params("pose_differencing"));
  Eigen::Quaterniond q_pose = Eigen::Quaterniond::Identity();
  double max_err = 0, max_turn = 0;
  for (int k = 0; k < 960 * 4; ++k) {
    const auto& s = flight.sample();
    if (k % 5 == 0) {  // a pose every 5th step: the IMU leads it by 0-4 steps
      est.onPose(s.t, s.p, s.q);
      q_pose = s.q;
    }
    est.onImu(s.t, s.f_meas, s.w_meas);
    VehicleState e;
    ASSERT_TRUE(est.state(&e)) << est.reason();
    EXPECT_DOUBLE_EQ(e.t, s.t);
    if (s.t > 0.1) {
      max_err = std::max(max_err, e.q.angularDistance(s.q));
      max_turn = std::max(max_turn, q_pose.angularDistance(s.q));
    }
    flight.step();
  }
  RecordProperty("attitude_error_rad", std::to_string(max_err));
  EXPECT_GT(max_turn, 2e-3);           // the held attitude would be this far off
  EXPECT_LT(max_err, 0.05 * max_turn);  // carried by the gyro: within 5 % of it
}

TEST(PoseDifferencing, DuplicateOrNonFinitePosesDropped) {
  StateEstimator est(params("pose_differencing"));
  EXPECT_TRUE(est.onPose(0.0, {0, 0, 1}, Eigen::Quaterniond::Identity()));
  EXPECT_FALSE(est.onPose(0.0, {0, 0, 1}, Eigen::Quaterniond::Identity()));
  EXPECT_FALSE(est.onPose(0.01, {NAN, 0, 1}, Eigen::Quaterniond::Identity()));
  EXPECT_FALSE(est.onImu(0.01, {0, 0, INFINITY}, {0, 0, 0}));
  EXPECT_EQ(est.droppedInputs(), 3u);
  EXPECT_TRUE(est.onPose(0.01, {0.01, 0, 1}, Eigen::Quaterniond::Identity()));
  VehicleState s;
  ASSERT_TRUE(est.state(&s));
  EXPECT_GT(s.v.x(), 0.0);
}

TEST(Stale, BothModesStopWhenInputsStop) {
  for (const std::string mode : {"pose_differencing", "ekf"}) {
    StateEstimator est(params(mode));
    VehicleState s;
    std::string why;
    EXPECT_FALSE(est.state(0.0, &s, &why));
    EXPECT_EQ(why, "no input yet");
    est.onImu(0.0, {0, 0, 9.81}, {0, 0, 0});
    EXPECT_FALSE(est.state(&s));
    EXPECT_EQ(est.reason(), "no pose yet (IMU only)");
    const double dt = 1.0 / 960;
    for (int k = 1; k <= 960; ++k) {
      if (k % 10 == 0) est.onPose(k * dt, {1, 2, 3}, Eigen::Quaterniond::Identity());
      est.onImu(k * dt, {0, 0, 9.81}, {0, 0, 0});
    }
    ASSERT_TRUE(est.state(&s)) << mode << ": " << est.reason();
    EXPECT_NEAR(s.t, 1.0, 1e-9);
    EXPECT_LT((s.p - Eigen::Vector3d(1, 2, 3)).norm(), 0.01) << mode;
    EXPECT_TRUE(est.state(1.05, &s, &why)) << why;
    EXPECT_FALSE(est.state(1.2, &s, &why)) << mode;
    EXPECT_NE(why.find("pose stale"), std::string::npos) << why;
    // IMU goes on, the pose has stopped: stale at the newest input too.
    for (int k = 961; k <= 1200; ++k) est.onImu(k * dt, {0, 0, 9.81}, {0, 0, 0});
    EXPECT_FALSE(est.state(&s)) << mode;
    EXPECT_NE(est.reason().find("pose stale"), std::string::npos) << est.reason();
    // Pose comes back, IMU stopped.
    for (int k = 1201; k <= 1400; k += 10) est.onPose(k * dt, {1, 2, 3}, Eigen::Quaterniond::Identity());
    EXPECT_FALSE(est.state(&s)) << mode;
    EXPECT_NE(est.reason().find("IMU stale"), std::string::npos) << est.reason();
  }
}

TEST(PoseSensor, RateLatencyNoiseAndSeed) {
  auto sp = sensorParams();
  PoseSensor a(sp, 5), b(sp, 5), c(sp, 6);
  std::vector<PoseMeasurement> got;
  const Eigen::Vector3d p(1, 2, 3);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  double first_delivery = -1;
  for (int k = 0; k < 96000; ++k) {
    const double t = k / 960.0;
    a.push(t, p, q);
    b.push(t, p, q);
    c.push(t, p, q);
    auto ma = a.poll(t), mb = b.poll(t), mc = c.poll(t);
    ASSERT_EQ(ma.size(), mb.size());
    for (size_t i = 0; i < ma.size(); ++i) {
      EXPECT_EQ(ma[i].p, mb[i].p);  // same seed, same noise
      if (first_delivery < 0) first_delivery = t;
      EXPECT_GE(t - ma[i].t, sp.latency - 1e-9);
      EXPECT_LT(t - ma[i].t, sp.latency + 1.0 / 960 + 1e-9);
      got.push_back(ma[i]);
    }
    if (!ma.empty() && !mc.empty()) {
      EXPECT_NE(ma[0].p, mc[0].p);
    }
  }
  EXPECT_NEAR(got.size(), 10000.0, 2.0);  // 100 Hz for 100 s
  EXPECT_NEAR(first_delivery, sp.latency, 1.0 / 960 + 1e-9);
  Eigen::Vector3d sum_sq_p = Eigen::Vector3d::Zero(), sum_sq_q = Eigen::Vector3d::Zero();
  for (const auto& m : got) {
    sum_sq_p += (m.p - p).cwiseAbs2();
    sum_sq_q += logq(q.conjugate() * m.q).cwiseAbs2();
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(std::sqrt(sum_sq_p(i) / got.size()), sp.position_std, 0.03 * sp.position_std);
    EXPECT_NEAR(std::sqrt(sum_sq_q(i) / got.size()), sp.attitude_std, 0.03 * sp.attitude_std);
  }
  EXPECT_DOUBLE_EQ(got[0].covariance(0, 0), sp.position_std * sp.position_std);
}

// NEES of the 15-state error over 20 seeded runs of the synthetic flight with the 100 Hz,
// 20 ms-delayed pose sensor: at 8 check times (1 s apart, nearly independent) the run-averaged
// NEES lies inside the two-sided 99 % chi-square bounds for 20 x 15 degrees of freedom, and the
// overall mean NEES / 15 is within [0.8, 1.2].
TEST(Ekf, NeesWithinChiSquareBounds) {
  const int runs = 20, dim = 15;
  const std::vector<double> checks = {2, 3, 4, 5, 6, 7, 8, 9};
  std::vector<double> avg(checks.size(), 0.0);
  double overall = 0;
  for (int r = 0; r < runs; ++r) {
    const EkfRun run = runEkf(r + 1, 9.5, true, checks);
    ASSERT_EQ(run.nees.size(), checks.size());
    for (size_t i = 0; i < checks.size(); ++i) avg[i] += run.nees[i] / runs;
    overall += run.nees_mean / runs;
  }
  const double lo = dr::test::chi2Quantile(runs * dim, -2.5758) / runs;
  const double hi = dr::test::chi2Quantile(runs * dim, 2.5758) / runs;
  for (size_t i = 0; i < checks.size(); ++i) {
    EXPECT_GT(avg[i], lo) << "t = " << checks[i];
    EXPECT_LT(avg[i], hi) << "t = " << checks[i];
  }
  EXPECT_GT(overall / dim, 0.8);
  EXPECT_LT(overall / dim, 1.2);
  RecordProperty("mean_nees_per_dof", std::to_string(overall / dim));
}

// Ignoring the 20 ms delay (applying each pose to the newest state) costs accuracy and
// consistency: at 13 m/s the pose is 0.26 m old.
TEST(Ekf, LatencyCompensationMatters) {
  const EkfRun with = runEkf(3, 8.0, true, {});
  const EkfRun without = runEkf(3, 8.0, false, {});
  EXPECT_LT(with.position_rmse, 0.05);
  EXPECT_LT(with.position_rmse * 2.0, without.position_rmse);
  EXPECT_GT(without.nees_mean / 15, 3.0);
}

// FlightGoggles' accelerometer reads its linear process noise (0.48 (m/s^2)^2 per sample), so the
// estimator must not add it again as unmeasured velocity noise: with the vehicle's 0.0005 (m/s)^2/s
// it is over-cautious (NEES well below 1); a vehicle whose kicks are unseen needs it.
TEST(Ekf, ProcessNoiseThatTheAccelerometerSeesIsNotAddedTwice) {
  double seen_tuned = 0, seen_doubled = 0, unseen_tuned = 0, unseen_untuned = 0;
  const int runs = 6;
  for (int r = 1; r <= runs; ++r) {
    seen_tuned += runEkf(r, 6.0, true, {}, -1, true).nees_mean / 15 / runs;
    seen_doubled += runEkf(r, 6.0, true, {}, 0.0005, true).nees_mean / 15 / runs;
    unseen_tuned += runEkf(r, 6.0, true, {}, 0.0005, false).nees_mean / 15 / runs;
    unseen_untuned += runEkf(r, 6.0, true, {}, 0.0, false).nees_mean / 15 / runs;
  }
  std::printf("[ ekf ] NEES/dof: kick seen, q 0 %.3f, q 0.0005 %.3f; kick unseen, q 0.0005 %.3f, q 0 %.3f\n",
              seen_tuned, seen_doubled, unseen_tuned, unseen_untuned);
  EXPECT_NEAR(seen_tuned, 1.0, 0.2);
  EXPECT_LT(seen_doubled, 0.8);
  EXPECT_NEAR(unseen_tuned, 1.0, 0.2);
  EXPECT_GT(unseen_untuned, 1.5);
}

// ---- figures for the notes (run: test_estimation --gtest_also_run_disabled_tests
//      --gtest_filter='*Figures*') ----

TEST(DISABLED_Figures, PoseDifferencingGains) {
  std::printf("mode 1 velocity error, 10 s flight at up to 13 m/s and 1.2 g, pose at 960 Hz\n");
  std::printf("%-28s %-12s %12s %12s\n", "filter", "pose noise", "rmse m/s", "max m/s");
  struct G { const char* name; double a, b; };
  for (double noise : {0.0, 0.001}) {
    for (G g : {G{"raw differencing (1, 1)", 1.0, 1.0}, G{"alpha-beta (0.8, 0.533)", 0.8, 0.5333},
                G{"alpha-beta (0.5, 0.1667)", 0.5, 0.1667}, G{"alpha-beta (0.2, 0.0222)", 0.2, 0.0222}}) {
      auto p = params("pose_differencing");
      p.alpha = g.a;
      p.beta = g.b;
      Flight::Options fo;
      fo.linear_process_noise = 0.0;
      Flight flight(fo);
      StateEstimator est(p);
      std::mt19937 rng(3);
      std::normal_distribution<double> n01;
      double max_err = 0, sq = 0;
      int n = 0;
      for (int k = 0; k < 9600; ++k) {
        const auto& s = flight.sample();
        est.onPose(s.t, s.p + noise * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)), s.q);
        VehicleState e;
        if (est.state(&e) && s.t > 0.5) {
          const double err = (e.v - s.v).norm();
          max_err = std::max(max_err, err);
          sq += err * err;
          ++n;
        }
        flight.step();
      }
      std::printf("%-28s %-12.3f %12.4f %12.4f\n", g.name, noise, std::sqrt(sq / n), max_err);
    }
  }
}

TEST(DISABLED_Figures, EkfConsistencyAndAccuracy) {
  const int runs = 20;
  std::printf("EKF, 20 seeded runs x 9.5 s, pose sensor 100 Hz, 0.05 m, 1 deg, 20 ms latency\n");
  std::printf("%-22s %12s %12s %12s %12s\n", "latency handling", "NEES/dof", "pos rmse m", "vel rmse m/s",
              "att rmse deg");
  for (bool comp : {true, false}) {
    double nees = 0, rp = 0, rv = 0, rq = 0;
    for (int r = 0; r < runs; ++r) {
      const EkfRun run = runEkf(r + 1, 9.5, comp, {});
      nees += run.nees_mean / runs / 15;
      rp += run.position_rmse / runs;
      rv += run.velocity_rmse / runs;
      rq += run.attitude_rmse / runs * 180 / M_PI;
    }
    std::printf("%-22s %12.3f %12.4f %12.4f %12.4f\n", comp ? "buffer + re-propagate" : "ignored", nees, rp, rv, rq);
  }
}

// ---- hardening: one bad sample never breaks an estimator for good --------------------------------

namespace {
// A vehicle at rest at (1, 2, 3): IMU at 960 Hz, pose at 96 Hz, from t0 for n IMU steps.
void feedRest(StateEstimator* est, double t0, int n, const Eigen::Vector3d& p = {1, 2, 3}) {
  const double dt = 1.0 / 960;
  for (int k = 0; k < n; ++k) {
    const double t = t0 + k * dt;
    if (k % 10 == 0) est->onPose(t, p, Eigen::Quaterniond::Identity());
    est->onImu(t, {0, 0, 9.81}, {0, 0, 0});
  }
}
}  // namespace

TEST(EstimatorHardening, OneStampFarAheadDoesNotMakeTheInputsStaleForever) {
  for (const std::string mode : {"pose_differencing", "ekf"}) {
    StateEstimator est(params(mode));
    feedRest(&est, 0.0, 960);
    VehicleState s;
    ASSERT_TRUE(est.state(&s)) << mode << ": " << est.reason();
    EXPECT_FALSE(est.onImu(1e6, {0, 0, 9.81}, {0, 0, 0}));                 // forged IMU stamp
    EXPECT_FALSE(est.onPose(1e6, {1, 2, 3}, Eigen::Quaterniond::Identity()));  // forged pose stamp
    feedRest(&est, 1.0, 96);  // 0.1 s of good input
    EXPECT_TRUE(est.state(&s)) << mode << ": " << est.reason();
    EXPECT_NEAR(s.t, 1.0 + 95.0 / 960, 1e-9) << mode;
    EXPECT_LT((s.p - Eigen::Vector3d(1, 2, 3)).norm(), 0.05) << mode;
  }
}

TEST(EstimatorHardening, AClockThatReallyJumpsIsRebased) {
  for (const std::string mode : {"pose_differencing", "ekf"}) {
    StateEstimator est(params(mode));
    feedRest(&est, 100.0, 960);
    feedRest(&est, 5.0, 960);  // the simulator restarted: time went back 96 s
    VehicleState s;
    EXPECT_TRUE(est.state(&s)) << mode << ": " << est.reason();
    EXPECT_NEAR(s.t, 5.0 + 959.0 / 960, 1e-9) << mode;
    EXPECT_GE(est.rebases(), 1u);
  }
}

TEST(EstimatorHardening, AbsurdFiniteSamplesAreRejectedAndTheStateStaysFinite) {
  for (const std::string mode : {"pose_differencing", "ekf"}) {
    StateEstimator est(params(mode));
    feedRest(&est, 0.0, 960);
    const double t = 1.0;
    EXPECT_FALSE(est.onImu(t, {0, 0, 1e300}, {0, 0, 0}));
    EXPECT_FALSE(est.onImu(t, {0, 0, 9.81}, {1e300, 0, 0}));
    EXPECT_FALSE(est.onPose(t, {1e300, 2, 3}, Eigen::Quaterniond::Identity()));
    EXPECT_FALSE(est.onPose(t, {1, 2, 3}, Eigen::Quaterniond(1e200, 0, 0, 0)));
    feedRest(&est, t, 96);
    VehicleState s;
    ASSERT_TRUE(est.state(&s)) << mode << ": " << est.reason();
    EXPECT_TRUE(s.p.allFinite() && s.v.allFinite() && s.q.coeffs().allFinite()) << mode;
    EXPECT_LT((s.p - Eigen::Vector3d(1, 2, 3)).norm(), 0.05) << mode;
    EXPECT_LT(s.v.norm(), 0.5) << mode;
    if (mode == "ekf") {
      EXPECT_TRUE(est.ekf().current().P.allFinite());
    }
  }
}

TEST(EstimatorHardening, EkfGatesAPoseFarOffAndReinitialisesWhenEveryPoseDisagrees) {
  StateEstimator est(params("ekf"));
  feedRest(&est, 0.0, 960);
  EXPECT_FALSE(est.onPose(1.0, {101, 2, 3}, Eigen::Quaterniond::Identity()));  // 100 m off: gated
  EXPECT_EQ(est.ekf().gated_poses(), 1u);
  VehicleState s;
  feedRest(&est, 1.0 + 1.0 / 960, 96);
  ASSERT_TRUE(est.state(&s));
  EXPECT_LT((s.p - Eigen::Vector3d(1, 2, 3)).norm(), 0.05);  // the outlier left no trace
  // The pose source moved for good (e.g. the map frame was re-anchored): after the gate's reset
  // count of disagreeing poses the filter starts over from them instead of flying blind.
  feedRest(&est, 2.0, 960, {40, 2, 3});
  ASSERT_TRUE(est.state(&s)) << est.reason();
  EXPECT_GE(est.ekf().resets(), 1u);
  EXPECT_LT((s.p - Eigen::Vector3d(40, 2, 3)).norm(), 0.05);
}

// The drone rests at the course's start pose until its IMU starts: the EKF starts there with start_*_std, not at
// the first pose the sensor reports (5 cm and 1 deg of noise); a far gate seen from the start is then placed within
// start_attitude_std x its distance. After a reset (a rebased clock, a diverged filter) a pose initialises it again.
TEST(Ekf, StartsAtTheKnownStartPoseNotAtTheFirstNoisyPose) {
  const StateEstimatorParams p = params("ekf");
  const Eigen::Vector3d p0(1, 2, 3), noisy = p0 + Eigen::Vector3d(0.05, -0.03, 0.02);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond q_noisy = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitX()));
  StateEstimator known(p), plain(p);
  known.startEkf(0.0, p0, q0);
  for (StateEstimator* est : {&known, &plain}) {
    est->onPose(0.0, noisy, q_noisy);
    est->onImu(1.0 / 960, {0, 0, 9.81}, {0, 0, 0});
  }
  VehicleState s, n;
  ASSERT_TRUE(known.state(&s));
  ASSERT_TRUE(plain.state(&n));
  EXPECT_LT((s.p - p0).norm(), 1e-6);
  EXPECT_LT(s.q.angularDistance(q0), 1e-6);
  EXPECT_NEAR(std::sqrt(known.covariance()(6, 6)), p.ekf.start_attitude_std, 0.05 * p.ekf.start_attitude_std);
  EXPECT_NEAR(std::sqrt(known.covariance()(0, 0)), p.ekf.start_position_std, 0.05 * p.ekf.start_position_std);
  EXPECT_LT((n.p - noisy).norm(), 1e-6);  // without it: the first pose, and its 1 deg
  EXPECT_NEAR(plain.ekf().current().q.angularDistance(q_noisy), 0.0, 1e-6);

  ImuPoseEkf ekf(p.ekf);
  ekf.setStart(0.0, p0, q0);
  ekf.reset();
  ASSERT_TRUE(ekf.onPose(0.0, noisy, q_noisy, StateEstimator::Mat6::Identity() * 1e-4));
  EXPECT_LT((ekf.current().p - noisy).norm(), 1e-9);
  EXPECT_THROW(ekf.setStart(0.0, Eigen::Vector3d(std::nan(""), 0, 0), q0), std::invalid_argument);
  EXPECT_THROW(ekf.setStart(std::nan(""), p0, q0), std::invalid_argument);  // a start time not finite
  StateEstimator differencing(params("pose_differencing"));
  EXPECT_THROW(differencing.startEkf(0.0, p0, q0), std::logic_error);
}

// With its start pose the EKF answers at once, at rest, before any pose (a world that waits for the first command
// gets one: the controller's odometry); on the IMU alone it flies for at most stale_timeout, then refuses until a
// pose comes; the first pose corrects it (the start pose stands in only for the poses measured before the IMU).
TEST(Ekf, AnswersFromItsStartPoseBeforeAnyPoseAndNotLongOnTheImuAlone) {
  const StateEstimatorParams p = params("ekf");
  const Eigen::Vector3d p0(1, 2, 3);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  StateEstimator est(p);
  VehicleState s;
  std::string why;
  EXPECT_FALSE(est.state(0.0, &s, &why));
  EXPECT_EQ(why, "no input yet");
  est.startEkf(0.0, p0, q0);
  ASSERT_TRUE(est.state(0.0, &s, &why)) << why;
  EXPECT_LT((s.p - p0).norm(), 1e-12);
  EXPECT_LT(s.q.angularDistance(q0), 1e-12);
  EXPECT_EQ(s.v.norm(), 0.0);
  EXPECT_TRUE(est.state(5.0, &s, &why)) << "disarmed, at rest: no input is stale yet: " << why;
  const double dt = 1.0 / 960;
  const Eigen::Vector3d f_rest = q0.conjugate() * Eigen::Vector3d(0, 0, 9.81);
  int k = 1;
  for (; k * dt <= 0.5 * p.stale_timeout; ++k) est.onImu(k * dt, f_rest, {0, 0, 0});
  ASSERT_TRUE(est.state(&s)) << est.reason();
  EXPECT_LT((s.p - p0).norm(), 1e-3);  // at rest: the IMU holds it there
  for (; k * dt <= 1.5 * p.stale_timeout; ++k) est.onImu(k * dt, f_rest, {0, 0, 0});
  EXPECT_FALSE(est.state(&s));
  EXPECT_EQ(est.reason().rfind("no pose yet: the IMU alone for", 0), 0u) << est.reason();
  const Eigen::Vector3d moved = p0 + Eigen::Vector3d(0.02, 0, 0);
  ASSERT_TRUE(est.onPose(k * dt, moved, q0, StateEstimator::Mat6::Identity() * 1e-6));
  est.onImu((k + 1) * dt, f_rest, {0, 0, 0});
  ASSERT_TRUE(est.state(&s)) << est.reason();
  EXPECT_LT((s.p - moved).norm(), 2e-3);

  // The start stamped on another clock than the IMU (the node's clock, later than the sensor's stamps): the first
  // IMU sample starts the filter's time, and the filter follows the IMU from there (not frozen at rest).
  StateEstimator late(p);
  late.startEkf(100.0, p0, q0);
  const Eigen::Vector3d f_up = q0.conjugate() * Eigen::Vector3d(0, 0, 9.81 + 2.0);  // 2 m/s^2 up
  for (int i = 1; i <= 48; ++i) late.onImu(i * dt, f_up, {0, 0, 0});
  ASSERT_TRUE(late.state(&s)) << late.reason();
  EXPECT_NEAR(s.t, 48 * dt, 1e-12);
  EXPECT_NEAR(s.v.z(), 2.0 * 47 * dt, 0.01);  // 47 steps of the zero-order hold
}
