// The drag estimated in flight (estimation/drag_estimator.h): the accelerometer's body x/y of a quadratic drag,
// with FlightGoggles' noise, gives the vehicle's coefficient; the planner's value moves from the prior only on
// evidence, in whole steps, after its hold.
#include <gtest/gtest.h>

#include <random>

#include "estimation/drag_estimator.h"

using namespace dr;

namespace {
// 960 Hz samples of a drone at 8-17 m/s in varied directions and attitudes, drag c, noise 0.7 m/s^2 per axis
// (FlightGoggles' process noise at 960 Hz); feeds `est` and returns the last time.
double fly(DragEstimator* est, double c, double seconds, uint32_t seed, double t0 = 0.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double t = t0;
  for (int k = 0; k < static_cast<int>(seconds * 960); ++k, t += 1.0 / 960) {
    const double phase = 0.7 * t + seed;
    const Eigen::Vector3d v = (12.5 + 4.5 * std::sin(phase)) * Eigen::Vector3d(std::cos(phase), std::sin(phase), 0.2 * u(rng)).normalized();
    const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(phase, Eigen::Vector3d::UnitZ()) *
                                                    Eigen::AngleAxisd(0.8 * std::sin(2 * phase), Eigen::Vector3d::UnitY()));
    const Eigen::Vector3d thrust(0, 0, 20.0);  // along body z: not seen in x/y
    const Eigen::Vector3d f = thrust - c * v.norm() * (q.conjugate() * v) + 0.7 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    est->add(f, v, q);
    est->planned(t);
  }
  return t;
}
}  // namespace

TEST(DragEstimator, FindsTheVehiclesDragFromAWrongPrior) {
  for (uint32_t seed = 0; seed < 5; ++seed) {
    DragEstimator est({0.07, 0.05, 0.7, 0.01, 0.5});
    EXPECT_EQ(est.planned(0.0), 0.07);
    const double t = fly(&est, 0.1, 2.0, seed);
    EXPECT_NEAR(est.estimate(), 0.1, 0.002) << seed;
    EXPECT_LT(est.stdDev(), 5e-4);
    EXPECT_NEAR(est.planned(t), 0.1, 1e-12) << seed;  // the prior and 3 whole steps
  }
}

TEST(DragEstimator, ARightPriorStaysExact) {
  // The vehicle's drag is the prior: the planner's value never leaves it (no step, so no re-timing).
  for (uint32_t seed = 0; seed < 5; ++seed) {
    DragEstimator est({0.1, 0.05, 0.7, 0.01, 0.5});
    DragEstimator twin({0.1, 0.05, 0.7, 0.01, 0.5});
    double t = 0.0;
    for (int k = 0; k < 20; ++k) {
      t = fly(&est, 0.1, 0.1, 100 * seed + k, t);
      ASSERT_EQ(est.planned(t), 0.1) << seed << " at " << t;
    }
    // A vehicle 30 % above it moves the plan: the same test fails where the estimate does not follow the data.
    fly(&twin, 0.13, 2.0, seed);
    EXPECT_NEAR(twin.planned(2.0), 0.13, 1e-12);
  }
}

TEST(DragEstimator, AStepWaitsForItsHold) {
  DragEstimator est({0.07, 0.05, 0.7, 0.01, 0.5});
  const double t = fly(&est, 0.1, 0.3, 7);  // the estimate is there within 0.3 s, the step not yet
  EXPECT_NEAR(est.estimate(), 0.1, 0.005);
  EXPECT_EQ(est.planned(t), 0.07);
  EXPECT_NEAR(est.planned(t + 0.5), 0.1, 1e-12);
}

TEST(DragEstimator, RefusesBadParametersAndIgnoresSamplesNotFinite) {
  EXPECT_THROW(DragEstimator({0.1, 0.0, 0.7, 0.01, 0.5}), std::invalid_argument);
  EXPECT_THROW(DragEstimator({-0.1, 0.05, 0.7, 0.01, 0.5}), std::invalid_argument);
  EXPECT_THROW(DragEstimator({0.1, 0.05, 0.7, 0.0, 0.5}), std::invalid_argument);
  DragEstimator est({0.1, 0.05, 0.7, 0.01, 0.5});
  est.add(Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d(10, 0, 0), Eigen::Quaterniond::Identity());
  est.add(Eigen::Vector3d(-10, 0, 9.8), Eigen::Vector3d(INFINITY, 0, 0), Eigen::Quaterniond::Identity());
  EXPECT_DOUBLE_EQ(est.estimate(), 0.1);
  EXPECT_DOUBLE_EQ(est.stdDev(), 0.05);
}
