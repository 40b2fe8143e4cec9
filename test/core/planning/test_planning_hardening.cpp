// Splines, trajectories, yaw and time allocation on degenerate input: a clear refusal (false / an
// error), never non-finite coefficients, never unbounded work.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "common/config.h"
#include "planning/time_allocation.h"
#include "planning/yaw.h"

using namespace dr;

namespace {
PlannerParams params() { return PlannerParams::load(std::string(DR_SOURCE_DIR) + "/config/profiles/thesis_normal.yaml"); }

template <int S>
bool solveWith(const Eigen::VectorXd& T, Trajectory* out) {
  typename MinDerivativeSpline<S>::State a = MinDerivativeSpline<S>::State::Zero(), b = a;
  b.col(0) = Eigen::Vector3d(10, 0, 0);
  Eigen::Matrix3Xd pts(3, T.size() - 1);
  for (int i = 0; i < pts.cols(); ++i) pts.col(i) = Eigen::Vector3d(10.0 * (i + 1) / T.size(), i % 2, 0);
  MinDerivativeSpline<S> s;
  return s.solve(a, b, pts, T, out);
}

bool allFinite(const Trajectory& t) {
  for (double c : t.coefficients())
    if (!std::isfinite(c)) return false;
  return true;
}
}  // namespace

TEST(PlanningHardening, SplineRefusesDurationsThatWouldGiveNonFiniteCoefficients) {
  const double denormal = std::numeric_limits<double>::denorm_min();
  const std::vector<Eigen::VectorXd> bad = {
      (Eigen::VectorXd(3) << 1e-200, 1.0, 1.0).finished(), (Eigen::VectorXd(2) << 1e308, 1.0).finished(),
      (Eigen::VectorXd(2) << denormal, 1.0).finished(), (Eigen::VectorXd(2) << NAN, 1.0).finished(),
      (Eigen::VectorXd(2) << -1.0, 1.0).finished(), (Eigen::VectorXd(2) << 1e5, 1.0).finished()};
  for (const auto& T : bad) {
    Trajectory keep;
    ASSERT_TRUE(solveWith<4>((Eigen::VectorXd(2) << 1.0, 1.0).finished(), &keep));
    const std::vector<double> before = keep.coefficients();
    EXPECT_FALSE(solveWith<4>(T, &keep)) << T.transpose();
    EXPECT_FALSE(solveWith<2>(T, &keep)) << T.transpose();
    EXPECT_EQ(keep.coefficients(), before);  // a refused solve leaves the output untouched
  }
  // At the limits the solve is accepted and finite.
  Trajectory t;
  EXPECT_TRUE(solveWith<4>((Eigen::VectorXd(3) << 1e-3, 1.0, 1e4).finished(), &t));
  EXPECT_TRUE(allFinite(t));
  // Waypoints beyond kMaxValue are refused.
  MinSnapSpline s;
  MinSnapSpline::State a = MinSnapSpline::State::Zero(), b = a;
  b(0, 0) = 1e300;
  EXPECT_FALSE(s.solve(a, b, Eigen::Matrix3Xd(3, 0), (Eigen::VectorXd(1) << 1.0).finished(), &t));
}

TEST(PlanningHardening, SamplingAndYawAreBoundedWork) {
  Trajectory t(0.0, 3, {1e4}, std::vector<double>(4 * 4, 0.0));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(t.sample(1e-12).empty());  // 1e16 samples: refused
  EXPECT_TRUE(t.sample(NAN).empty());
  EXPECT_EQ(t.sample(1.0).size(), 10001u);
  // Yaw on a 1e9 s piece (built in place, as the planners build theirs: the message constructor refuses
  // it): sampled coarsely (the int sample count used to overflow), finite.
  Trajectory long_one;
  long_one.reset(0.0, 3, 1);
  for (int d = 0; d < Trajectory::kDims; ++d)
    for (int k = 0; k <= 3; ++k) long_one.coeffs(0, d)[k] = (d == 0 && k == 1) ? 1.0 : 0.0;  // x = s
  long_one.setDuration(0, 1e9);
  long_one.finalize();
  YawParams yp = params().yaw;
  assignYawFromVelocity(&long_one, 0.0, yp);
  EXPECT_TRUE(allFinite(long_one));
  EXPECT_NEAR(long_one.yaw(5e8), 0.0, 1e-6);  // heading along +x
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("wall_s", std::to_string(wall));  // bounded: a fraction of a second, not hours
}

// Found by fuzz_trajectory: yaw assignment on a trajectory of order 0 wrote past its coefficient
// vector (the cubic Hermite branch assumed at least a linear polynomial).
TEST(PlanningHardening, YawOnLowOrderTrajectories) {
  for (int order = 0; order <= 3; ++order) {
    std::vector<double> c(2 * 4 * (order + 1), 0.0);
    if (order >= 1) c[1] = 2.0;  // piece 0: x = 2 s
    Trajectory t(0.0, order, {1.0, 2.0}, c);
    assignYawFromVelocity(&t, 0.3, params().yaw);
    for (double v : t.coefficients()) EXPECT_TRUE(std::isfinite(v)) << order;
    EXPECT_NEAR(t.yaw(0.0), 0.3, 1e-9) << order;  // starts at yaw0
  }
}

// A trajectory from a message is refused at the door when evaluating it could overflow.
TEST(PlanningHardening, MessageTrajectoriesMustStayWithinBounds) {
  std::vector<double> c(4 * 8, 0.0);
  c[7] = 1e300;  // x = 1e300 s^7: finite coefficient, infinite position
  EXPECT_THROW(Trajectory(0.0, 7, {2.0}, c), std::invalid_argument);
  c[7] = 1.0;
  EXPECT_THROW(Trajectory(0.0, 7, {1e5}, c), std::invalid_argument);  // a piece of 28 hours
  EXPECT_THROW(Trajectory(1e300, 7, {1.0}, c), std::invalid_argument);
  const Trajectory ok(0.0, 7, {2.0}, c);
  EXPECT_DOUBLE_EQ(ok.position(1.0).x(), 1.0);
}
