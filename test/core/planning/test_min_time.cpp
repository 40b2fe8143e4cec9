// Minimum-time allocation (planning/min_time.h): the analytic gradient against central finite differences
// (each penalty term alone and all together, durations and every waypoint coordinate, then the optimiser's
// variables with free crossings), the optimum against the thesis allocation, and refused input.
#include <gtest/gtest.h>

#include <random>

#include "planning/min_time.h"
#include "planning/planner_params.h"
#include "planning/time_allocation.h"

using namespace dr;

namespace {

DynamicLimits looseLimits(double drag) {
  DynamicLimits l;
  l.v_max = 100;
  l.a_max = 1000;
  l.thrust_accel_min = 0.0;
  l.thrust_accel_max = 1000;
  l.roll_pitch_rate_max = 1000;
  l.tilt_max_deg = 90;
  l.drag_coefficient = drag;
  return l;
}

struct Problem {
  MinTimeAllocator::State start, end;
  Eigen::Matrix3Xd points;
  Eigen::VectorXd T;
};

Problem randomProblem(int N, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ut(0.5, 1.5);
  Problem p;
  p.start << Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3.0;
  p.points.resize(3, N - 1);
  for (int i = 0; i < N - 1; ++i) p.points.col(i) = Eigen::Vector3d(6.0 * (i + 1) + 2 * u(rng), 4 * u(rng), 2 + 1.5 * u(rng));
  p.end << Eigen::Vector3d(6.0 * N, 3 * u(rng), 2), Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3.0;
  p.T.resize(N);
  for (int i = 0; i < N; ++i) p.T[i] = ut(rng);
  return p;
}

// Largest |analytic - central difference| relative to max(|fd|, 1e-3 |fd|_inf) over all entries, by a
// functor f(x) -> value; h relative to the entry.
template <class F>
double worstRelativeError(const Eigen::VectorXd& x, const Eigen::VectorXd& g, F f) {
  Eigen::VectorXd fd(x.size());
  for (int k = 0; k < x.size(); ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
    Eigen::VectorXd xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    fd[k] = (f(xp) - f(xm)) / (2 * h);
  }
  const double scale = std::max(1e-3 * fd.cwiseAbs().maxCoeff(), 1e-9);
  double worst = 0.0;
  for (int k = 0; k < x.size(); ++k) worst = std::max(worst, std::abs(g[k] - fd[k]) / std::max(std::abs(fd[k]), scale));
  return worst;
}

// Gradient in the raw variables (T, then every inner waypoint coordinate) of a problem and allocator.
double rawGradientError(MinTimeAllocator* a, const Problem& p) {
  EXPECT_EQ(a->setProblem(p.start, p.end, p.points, {}), "");
  const int N = static_cast<int>(p.T.size());
  Eigen::VectorXd gT;
  Eigen::Matrix3Xd gP;
  const double J = a->value(p.T, p.points, &gT, &gP);
  EXPECT_TRUE(std::isfinite(J));
  Eigen::VectorXd x(N + 3 * (N - 1)), g(x.size());
  x << p.T, Eigen::Map<const Eigen::VectorXd>(p.points.data(), 3 * (N - 1));
  g << gT, Eigen::Map<const Eigen::VectorXd>(gP.data(), 3 * (N - 1));
  return worstRelativeError(x, g, [&](const Eigen::VectorXd& y) {
    Eigen::Matrix3Xd P = Eigen::Map<const Eigen::Matrix3Xd>(y.data() + N, 3, N - 1);
    return a->value(y.head(N), P);
  });
}

struct TermCase {
  unsigned bit;
  int index;  // in MinTimeTerms::penalty
  DynamicLimits limits;
  double floor_z;
};

std::vector<TermCase> termCases(double drag) {
  std::vector<TermCase> cs;
  DynamicLimits l = looseLimits(drag);
  l.v_max = 5.0;
  cs.push_back({MinTimeParams::kSpeed, 0, l, -1e9});
  l = looseLimits(drag);
  l.a_max = 6.0;
  cs.push_back({MinTimeParams::kAccel, 1, l, -1e9});
  l = looseLimits(drag);
  l.thrust_accel_max = 13.0;
  cs.push_back({MinTimeParams::kThrustMax, 2, l, -1e9});
  l = looseLimits(drag);
  l.thrust_accel_min = 9.0;
  cs.push_back({MinTimeParams::kThrustMin, 3, l, -1e9});
  l = looseLimits(drag);
  l.tilt_max_deg = 15.0;
  cs.push_back({MinTimeParams::kTilt, 4, l, -1e9});
  l = looseLimits(drag);
  l.roll_pitch_rate_max = 0.8;
  cs.push_back({MinTimeParams::kRate, 5, l, -1e9});
  cs.push_back({MinTimeParams::kFloor, 6, looseLimits(drag), 2.0});
  return cs;
}

}  // namespace

// The velocity-form solve is the spline's: same cost as MinDerivativeSpline<2> on random problems.
TEST(MinTime, EffortIsTheSplineCost) {
  for (unsigned seed = 0; seed < 5; ++seed) {
    const Problem p = randomProblem(2 + seed, seed);
    MinTimeParams mp;
    mp.terms = 0;
    MinTimeAllocator a(looseLimits(0.1), mp);
    ASSERT_EQ(a.setProblem(p.start, p.end, p.points, {}), "");
    a.value(p.T, p.points);
    MinAccelerationSpline s;
    Trajectory tr;
    ASSERT_TRUE(s.solve(p.start, p.end, p.points, p.T, &tr));
    EXPECT_NEAR(a.lastTerms().effort, s.cost(), 1e-9 * s.cost());
    EXPECT_NEAR(a.lastTerms().time, p.T.sum(), 1e-12);
    // A free end (MinAccelerationSpline::freeEnd): the same, with the end velocity an unknown.
    const MinTimeAllocator::State end = MinAccelerationSpline::freeEndAt(p.end.col(0));
    ASSERT_EQ(a.setProblem(p.start, end, p.points, {}), "");
    a.value(p.T, p.points);
    ASSERT_TRUE(s.solve(p.start, end, p.points, p.T, &tr));
    EXPECT_NEAR(a.lastTerms().effort, s.cost(), 1e-9 * s.cost());
  }
}

// Every penalty term alone (each in a case that violates it), with and without drag, and all together:
// dJ/dT and dJ/dq (every inner waypoint coordinate) against central differences.
TEST(MinTime, GradientOfEachTermMatchesFiniteDifferences) {
  double worst = 0.0;
  for (double drag : {0.0, 0.1}) {
    for (const TermCase& tc : termCases(drag)) {
      for (unsigned seed = 0; seed < 3; ++seed) {
        const Problem p = randomProblem(5 + seed, 100 + seed);
        MinTimeParams mp;
        mp.terms = tc.bit;
        mp.floor_z = tc.floor_z;
        mp.effort_weight = 1e-2;
        mp.penalty_weight = 10.0;
        MinTimeAllocator a(tc.limits, mp);
        const double err = rawGradientError(&a, p);
        EXPECT_GT(a.lastTerms().penalty[tc.index], 0.0) << "term " << tc.index << " not active, seed " << seed;
        EXPECT_LT(err, 1e-5) << "term " << tc.index << " drag " << drag << " seed " << seed;
        worst = std::max(worst, err);
      }
    }
  }
  // All terms at once, the default profile's kind of limits made tight.
  DynamicLimits l = looseLimits(0.1);
  l.v_max = 6;
  l.a_max = 8;
  l.thrust_accel_min = 8;
  l.thrust_accel_max = 14;
  l.tilt_max_deg = 20;
  l.roll_pitch_rate_max = 1.0;
  MinTimeParams mp;
  mp.floor_z = 1.5;
  MinTimeAllocator a(l, mp);
  for (unsigned seed = 0; seed < 3; ++seed) {
    Problem p = randomProblem(8, 200 + seed);
    const double err = rawGradientError(&a, p);
    for (int k = 0; k < 7; ++k) EXPECT_GT(a.lastTerms().penalty[k], 0.0) << "term " << k;
    EXPECT_LT(err, 1e-5) << "seed " << seed;
    worst = std::max(worst, err);
    p.end = MinAccelerationSpline::freeEndAt(p.end.col(0));  // a free end: its velocity an unknown too
    const double err_free = rawGradientError(&a, p);
    EXPECT_LT(err_free, 1e-5) << "free end, seed " << seed;
    worst = std::max(worst, err_free);
  }
  std::printf("worst relative gradient error %.2e\n", worst);
}

// The optimiser's variables: log-durations and the crossings' sine-mapped offsets (two groups, one of two
// waypoints moving together), against central differences.
TEST(MinTime, GradientOfVariablesMatchesFiniteDifferences) {
  DynamicLimits l = looseLimits(0.1);
  l.v_max = 8;
  l.thrust_accel_max = 16;
  l.tilt_max_deg = 30;
  l.roll_pitch_rate_max = 1.5;
  MinTimeParams mp;
  mp.floor_z = 1.5;
  MinTimeAllocator a(l, mp);
  for (unsigned seed = 0; seed < 4; ++seed) {
    const Problem p = randomProblem(7, 300 + seed);
    std::vector<CrossingGroup> groups(2);
    groups[0].points = {1, 2};
    groups[0].axes << 0, 0, 1, 0, 0, 1;
    groups[0].lo = Eigen::Vector2d(-0.8, -0.3);
    groups[0].hi = Eigen::Vector2d(0.8, 0.6);
    groups[1].points = {4};
    groups[1].axes << 0.6, 0, 0.8, 0, 0, 1;
    groups[1].lo = Eigen::Vector2d(-1.0, 0.0);
    groups[1].hi = Eigen::Vector2d(0.5, 0.5);
    ASSERT_EQ(a.setProblem(p.start, p.end, p.points, groups), "");
    Eigen::Matrix2Xd off(2, 2);
    off << 0.3, -0.5, 0.1, 0.2;
    const Eigen::VectorXd x = a.encode(p.T, off);
    ASSERT_EQ(x.size(), 7 + 4);
    Eigen::VectorXd g;
    ASSERT_TRUE(std::isfinite(a.valueOf(x, &g)));
    const double err = worstRelativeError(x, g, [&](const Eigen::VectorXd& y) { return a.valueOf(y, nullptr); });
    EXPECT_LT(err, 1e-5) << "seed " << seed;
    std::printf("seed %u: worst relative gradient error %.2e\n", seed, err);
    EXPECT_GT(g.tail(4).cwiseAbs().maxCoeff(), 0.0);  // the crossings do move J
  }
}

// The check can fail: a gradient off by 1e-4 (relative) in one entry is caught.
TEST(MinTime, GradientCheckCatchesAWrongGradient) {
  const Problem p = randomProblem(6, 7);
  DynamicLimits l = looseLimits(0.1);
  l.v_max = 6;
  l.roll_pitch_rate_max = 1.0;
  MinTimeAllocator a(l, MinTimeParams());
  ASSERT_EQ(a.setProblem(p.start, p.end, p.points, {}), "");
  Eigen::VectorXd gT;
  a.value(p.T, p.points, &gT, nullptr);
  auto f = [&](const Eigen::VectorXd& y) { return a.value(y, p.points); };
  EXPECT_LT(worstRelativeError(p.T, gT, f), 1e-5);
  Eigen::VectorXd wrong = gT;
  wrong[2] *= 1.0 + 1e-4;
  EXPECT_GT(worstRelativeError(p.T, wrong, f), 1e-5);
}

// A slalom from rest with the default profile's limits: the optimum holds every limit on samples and is
// faster than the thesis allocation with tightening (the race's). A warm re-solve from it stays as fast.
TEST(MinTime, FeasibleAndFasterThanThesis) {
  const PlannerParams pp = PlannerParams::load(std::string(DR_SOURCE_DIR) + "/config/profiles/generalist.yaml");
  MinAccelerationSpline::State start, end;
  start << Eigen::Vector3d(0, 0, 2), Eigen::Vector3d::Zero();
  Eigen::Matrix3Xd points(3, 5);
  points << 10, 20, 30, 40, 50, 3, -3, 3, -3, 3, 3, 4, 2.5, 4, 3;
  end << Eigen::Vector3d(60, 0, 3), Eigen::Vector3d(3, 0, 0);
  TimeAllocator<2> thesis(pp.limits, pp.allocation);
  Trajectory t1, t2;
  const AllocationResult r1 = thesis.thesis(start, end, points, &t1);
  ASSERT_TRUE(r1.solved && r1.within_limits);
  ASSERT_TRUE(evaluateLimits(t1, 16, pp.limits.drag_coefficient).allWithin(pp.limits));
  MinTimeParams mp;
  mp.max_seconds = 1.0;
  mp.floor_z = 0.5;
  MinTimeAllocator a(pp.limits, mp);
  const MinTimeResult r2 = a.solve(start, end, points, {}, Eigen::VectorXd(), &t2);
  ASSERT_TRUE(r2.solved) << r2.error;
  EXPECT_TRUE(r2.within_limits);
  // Between the samples (4 times denser) a limit may be passed a little, by both allocations (the body rate
  // peaks between samples in a sharp turn): printed, and bounded at 5 %.
  for (const Trajectory* t : {&t1, &t2}) {
    const LimitReport dense = evaluateLimits(*t, 64, pp.limits.drag_coefficient);
    std::printf("%s, 64 samples per piece: thrust %.4f tilt %.4f rate %.4f speed %.4f accel %.4f of the limits\n",
                t == &t1 ? "thesis" : "min-time", dense.max_thrust_accel / pp.limits.thrust_accel_max,
                dense.max_tilt_deg / pp.limits.tilt_max_deg, dense.max_body_rate / pp.limits.roll_pitch_rate_max,
                dense.max_speed / pp.limits.v_max, dense.max_accel / pp.limits.a_max);
    if (t == &t2) EXPECT_TRUE(dense.allWithin(pp.limits, 0.05));
  }
  EXPECT_LT(r2.total_time, r1.total_time);
  std::printf("thesis %.3f s, min-time %.3f s (%d iterations)\n", r1.total_time, r2.total_time, r2.iterations);
  Trajectory t3;
  const MinTimeResult r3 = a.solve(start, end, points, {}, r2.durations, &t3);
  ASSERT_TRUE(r3.solved);
  EXPECT_TRUE(r3.within_limits);
  EXPECT_LT(r3.total_time, r2.total_time + 1e-3);
  EXPECT_LT(r3.iterations, r2.iterations);
}

// The long horizon's two constraints: a speed cap on the second half of a piece (the approach to an
// uncertain gate) holds on its samples and binds (the uncapped plan is faster there), and a fixed first
// duration is kept exactly while the rest is optimised.
TEST(MinTime, PieceSpeedCapAndFixedFirstDuration) {
  const PlannerParams pp = PlannerParams::load(std::string(DR_SOURCE_DIR) + "/config/profiles/generalist.yaml");
  MinAccelerationSpline::State start, end;
  start << Eigen::Vector3d(0, 0, 2), Eigen::Vector3d::Zero();
  Eigen::Matrix3Xd points(3, 3);
  points << 15, 30, 45, 0, 4, 0, 3, 3, 3;
  end << Eigen::Vector3d(60, 4, 3), Eigen::Vector3d(3, 0, 0);
  MinTimeParams mp;
  mp.max_seconds = 1.0;
  MinTimeAllocator a(pp.limits, mp);
  Trajectory free_tr, capped_tr, fixed_tr;
  const MinTimeResult r0 = a.solve(start, end, points, {}, Eigen::VectorXd(), &free_tr);
  ASSERT_TRUE(r0.solved) << r0.error;
  Eigen::VectorXd cap = Eigen::VectorXd::Constant(4, 1e300);
  cap[2] = 8.0;  // the approach to the third waypoint
  const MinTimeResult r1 = a.solve(start, end, points, {}, r0.durations, &capped_tr, 0.0, nullptr, &cap);
  ASSERT_TRUE(r1.solved) << r1.error;
  double vmax_tail_free = 0.0, vmax_tail = 0.0;
  const int K = mp.samples_per_piece;
  for (int k = K / 2; k <= K; ++k) {
    vmax_tail_free = std::max(vmax_tail_free, free_tr.pieceDerivative(2, free_tr.durations()[2] * k / K, 1).norm());
    vmax_tail = std::max(vmax_tail, capped_tr.pieceDerivative(2, capped_tr.durations()[2] * k / K, 1).norm());
  }
  EXPECT_GT(vmax_tail_free, 9.0);       // the cap binds
  EXPECT_LE(vmax_tail, 8.0 * 1.001);    // and holds on the samples
  EXPECT_GT(r1.total_time, r0.total_time);
  const double first = 0.8 * r0.durations[0];
  const MinTimeResult r2 = a.solve(start, end, points, {}, r0.durations, &fixed_tr, 0.0, nullptr, nullptr, first);
  ASSERT_TRUE(r2.solved) << r2.error;
  EXPECT_NEAR(r2.durations[0], first, 1e-9);
  EXPECT_NEAR(fixed_tr.durations()[0], first, 1e-9);
  EXPECT_GT(std::abs(r2.durations[1] - r0.durations[1]), 1e-3);  // the others moved
  // Bad constraints are refused, naming them.
  Eigen::VectorXd bad = Eigen::VectorXd::Constant(3, 8.0);
  EXPECT_NE(a.solve(start, end, points, {}, r0.durations, &fixed_tr, 0.0, nullptr, &bad).error.find("speed limits"),
            std::string::npos);
  EXPECT_FALSE(a.solve(start, end, points, {}, r0.durations, &fixed_tr, 0.0, nullptr, nullptr, -1.0).solved);
}

// limits.tilt_gate_deg: a descending slalom at speed, where the tilt binds, keeps the tilt within 75 deg on the
// samples within 2 m of a waypoint and passes it between them; with the near limit off the tilt near the
// waypoints passes 75 deg (the rule binds) and the plan is faster, with 75 deg everywhere it is slower.
TEST(MinTime, NearAWaypointTheTiltKeepsItsReserve) {
  const PlannerParams pp = PlannerParams::load(std::string(DR_SOURCE_DIR) + "/config/profiles/generalist.yaml");
  ASSERT_EQ(pp.limits.tilt_max_deg, 80.0);
  ASSERT_EQ(pp.limits.tilt_gate_deg, 75.0);
  ASSERT_EQ(pp.limits.tilt_gate_distance, 2.0);
  MinAccelerationSpline::State start, end;
  start << Eigen::Vector3d(0, 0, 14), Eigen::Vector3d(12, 0, 0);
  Eigen::Matrix3Xd points(3, 4);
  points << 20, 40, 60, 80, 6, -6, 6, -6, 11, 8, 5, 2;
  end << Eigen::Vector3d(100, 0, 1.5), Eigen::Vector3d(10, 0, 0);
  MinTimeParams mp;
  mp.max_seconds = 1.0;
  // The largest tilt of a + c |v| v + g z on dense samples, within 2 m of an inner waypoint and anywhere.
  auto tilts = [&](const Trajectory& t) {
    double near = 0.0, any = 0.0;
    for (int i = 0; i < t.pieces(); ++i)
      for (int k = 0; k <= 64; ++k) {
        const double s = t.durations()[i] * k / 64;
        const Eigen::Vector3d p = t.pieceDerivative(i, s, 0), v = t.pieceDerivative(i, s, 1);
        const Eigen::Vector3d f = t.pieceDerivative(i, s, 2) + pp.limits.drag_coefficient * v.norm() * v +
                                  Eigen::Vector3d(0, 0, kGravity);
        const double tilt = std::atan2(f.head<2>().norm(), f.z()) * 180.0 / M_PI;
        any = std::max(any, tilt);
        for (int w = 0; w < points.cols(); ++w)
          if ((p - points.col(w)).norm() < 2.0) near = std::max(near, tilt);
      }
    return std::make_pair(near, any);
  };
  DynamicLimits off = pp.limits, tight = pp.limits;
  off.tilt_gate_deg = 0.0;
  tight.tilt_gate_deg = 0.0;
  tight.tilt_max_deg = 75.0;
  Trajectory t_on, t_off, t_tight;
  const MinTimeResult on = MinTimeAllocator(pp.limits, mp).solve(start, end, points, {}, Eigen::VectorXd(), &t_on);
  const MinTimeResult free = MinTimeAllocator(off, mp).solve(start, end, points, {}, Eigen::VectorXd(), &t_off);
  const MinTimeResult t75 = MinTimeAllocator(tight, mp).solve(start, end, points, {}, Eigen::VectorXd(), &t_tight);
  ASSERT_TRUE(on.solved && free.solved && t75.solved) << on.error << free.error << t75.error;
  const auto [near_on, any_on] = tilts(t_on);
  const auto [near_off, any_off] = tilts(t_off);
  std::printf("tilt near a waypoint / anywhere: %.1f / %.1f deg (%.3f s); off %.1f / %.1f deg (%.3f s); 75 deg "
              "everywhere %.3f s\n",
              near_on, any_on, on.total_time, near_off, any_off, free.total_time, t75.total_time);
  EXPECT_GT(near_off, 76.0);                // the near limit binds on this course
  EXPECT_LE(near_on, 75.0 * 1.01);          // and holds (the samples' spacing: 1 %)
  EXPECT_GT(any_on, 75.0 * 1.01);           // the far limit is 80, not 75
  EXPECT_LE(any_on, 80.0 * 1.01);
  EXPECT_GT(on.total_time, free.total_time);
  EXPECT_LT(on.total_time, t75.total_time);
}

// Free crossings: the optimum is not slower than with the crossings fixed at the centres, and stays in the boxes.
TEST(MinTime, FreeCrossingsStayInTheirBoxes) {
  const PlannerParams pp = PlannerParams::load(std::string(DR_SOURCE_DIR) + "/config/profiles/generalist.yaml");
  MinAccelerationSpline::State start, end;
  start << Eigen::Vector3d(0, 0, 2), Eigen::Vector3d::Zero();
  Eigen::Matrix3Xd points(3, 4);
  points << 10, 20, 30, 40, 3, -3, 3, -3, 3, 4, 2.5, 4;
  end << Eigen::Vector3d(50, 0, 3), Eigen::Vector3d(3, 0, 0);
  std::vector<CrossingGroup> groups(4);
  for (int g = 0; g < 4; ++g) {
    groups[g].points = {g};
    groups[g].axes << 0, 0, 1, 0, 0, 1;  // gates facing +x: width along y, height along z
    groups[g].lo = Eigen::Vector2d(-0.7, -0.7);
    groups[g].hi = Eigen::Vector2d(0.7, 0.7);
  }
  MinTimeParams mp;
  mp.max_seconds = 1.0;
  MinTimeAllocator a(pp.limits, mp);
  Trajectory t1, t2;
  const MinTimeResult fixed = a.solve(start, end, points, {}, Eigen::VectorXd(), &t1);
  const MinTimeResult free = a.solve(start, end, points, groups, Eigen::VectorXd(), &t2);
  ASSERT_TRUE(fixed.solved && free.solved);
  EXPECT_TRUE(free.within_limits);
  EXPECT_LT(free.total_time, fixed.total_time);
  for (int g = 0; g < 4; ++g) {
    EXPECT_LE(free.offsets.col(g).cwiseAbs().maxCoeff(), 0.7 + 1e-12);
    EXPECT_NEAR((free.points.col(g) - points.col(g) - groups[g].axes * free.offsets.col(g)).norm(), 0.0, 1e-12);
  }
  std::printf("fixed crossings %.3f s, free %.3f s\n", fixed.total_time, free.total_time);
}

TEST(MinTime, RefusesBadInput) {
  const PlannerParams pp = PlannerParams::load(std::string(DR_SOURCE_DIR) + "/config/profiles/generalist.yaml");
  MinAccelerationSpline::State start, end;
  start << Eigen::Vector3d(0, 0, 2), Eigen::Vector3d::Zero();
  end << Eigen::Vector3d(20, 0, 2), Eigen::Vector3d::Zero();
  Eigen::Matrix3Xd points(3, 1);
  points << 10, 0, 2;
  MinTimeAllocator a(pp.limits, MinTimeParams());
  Trajectory out;
  const uint64_t id = out.id();
  auto refused = [&](const MinTimeResult& r) {
    EXPECT_FALSE(r.solved);
    EXPECT_FALSE(r.error.empty());
    EXPECT_EQ(out.id(), id);
    EXPECT_TRUE(out.empty());
  };
  Eigen::Matrix3Xd nan = points;
  nan(1, 0) = std::nan("");
  refused(a.solve(start, end, nan, {}, Eigen::VectorXd(), &out));
  MinAccelerationSpline::State bad = start;
  bad(0, 1) = INFINITY;
  refused(a.solve(bad, end, points, {}, Eigen::VectorXd(), &out));
  MinAccelerationSpline::State half_free = end;
  half_free(2, 1) = NAN;  // one NaN of the end velocity: a bad end, not a free one (freeEndAt)
  refused(a.solve(start, half_free, points, {}, Eigen::VectorXd(), &out));
  refused(a.solve(start, end, points, {}, Eigen::VectorXd::Ones(3), &out));       // 3 durations for 2 pieces
  refused(a.solve(start, end, points, {}, Eigen::Vector2d(1.0, -1.0), &out));     // a negative duration
  refused(a.solve(start, end, points, {}, Eigen::Vector2d(1.0, NAN), &out));
  std::vector<CrossingGroup> g(1);
  g[0].points = {1};  // only waypoint 0 is inner
  g[0].axes.setIdentity();
  refused(a.solve(start, end, points, g, Eigen::VectorXd(), &out));
  g[0].points = {};  // zero waypoints in a group
  refused(a.solve(start, end, points, g, Eigen::VectorXd(), &out));
  MinTimeAllocator z{DynamicLimits(), MinTimeParams()};  // zero limits
  refused(z.solve(start, end, points, {}, Eigen::VectorXd(), &out));
  MinTimeParams k0;
  k0.samples_per_piece = 0;
  refused(MinTimeAllocator(pp.limits, k0).solve(start, end, points, {}, Eigen::VectorXd(), &out));
  // Zero pieces cannot be asked for (N = points + 1); a value without a problem, or at bad durations, is NaN.
  MinTimeAllocator fresh(pp.limits, MinTimeParams());
  EXPECT_TRUE(std::isnan(fresh.value(Eigen::VectorXd(), Eigen::Matrix3Xd(3, 0))));
  ASSERT_EQ(a.setProblem(start, end, points, {}), "");
  EXPECT_TRUE(std::isnan(a.value(Eigen::Vector2d(1.0, 0.0), points)));
  EXPECT_TRUE(std::isnan(a.value(Eigen::VectorXd::Ones(3), points)));
  // One piece, no inner waypoint: solved.
  const MinTimeResult one = a.solve(start, end, Eigen::Matrix3Xd(3, 0), {}, Eigen::VectorXd(), &out);
  EXPECT_TRUE(one.solved) << one.error;
  EXPECT_EQ(out.pieces(), 1);
}
