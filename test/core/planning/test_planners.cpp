// Time allocation, yaw, gates, long/short horizon planners, sequencer, params.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>

#include "common/config.h"
#include "common/types.h"
#include "planning/crossings.h"
#include "planning/gate_sequencer.h"
#include "planning/gates.h"
#include "planning/long_horizon.h"
#include "planning/short_horizon.h"
#include "planning/time_allocation.h"
#include "planning/yaw.h"

using namespace dr;

namespace {
const std::string kConfig = std::string(DR_SOURCE_DIR) + "/config/profiles/thesis_normal.yaml";

PlannerParams params() { return PlannerParams::load(kConfig); }

// The AlphaPilot final course: nominal gates in race order (challenge files).
std::vector<GateWaypoint> alphapilotGates(Eigen::Vector3d* start) {
  const YAML::Node ch = YAML::LoadFile(alphapilotFile("challenge_final.yaml"));
  const YAML::Node nom = YAML::LoadFile(alphapilotFile("nominal_gate_locations.yaml"));
  const auto ip = ch["flightgoggles_uav_dynamics"]["init_pose"].as<std::vector<double>>();
  *start = Eigen::Vector3d(ip[0], ip[1], ip[2]);
  std::vector<GateWaypoint> gates;
  for (const auto& name : ch["gate_names"].as<std::vector<std::string>>()) {
    const auto c = nom[name]["nominal_location"].as<std::vector<std::vector<double>>>();
    std::array<Eigen::Vector3d, 4> k;
    for (int i = 0; i < 4; ++i) k[i] = Eigen::Vector3d(c[i][0], c[i][1], c[i][2]);
    gates.push_back(gateFromCorners(name, k, Eigen::Vector3d::UnitX()));
  }
  orientGates(&gates, *start);
  return gates;
}

VehicleState stateAt(const Eigen::Vector3d& p, double t = 0.0, double yaw = 0.0) {
  VehicleState s;
  s.t = t;
  s.p = p;
  s.q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return s;
}

// The least room the path [t0, end] leaves inside gate b's frame (its half-opening less the path's offset along each
// axis) where it is within 0.1 m of the plane plus the 0.15 m sphere (the frame's depth) and 3 m of the centre.
double roomInsideFrame(const Trajectory& tr, const GateWaypoint& b, double t0) {
  double least = 1e9;
  for (double t = t0; t <= tr.endTime(); t += 0.001) {
    const Eigen::Vector3d d = tr.position(t) - b.center;
    if (std::abs(d.dot(b.normal)) > 0.1 + 0.15 || d.norm() > 3.0) continue;
    least = std::min({least, b.half_width - std::abs(d.dot(gateWidthAxis(b))),
                      b.half_height - std::abs(d.dot(gateHeightAxis(b)))});
  }
  return least;
}

template <int S>
void zigzag(typename MinDerivativeSpline<S>::State* start, typename MinDerivativeSpline<S>::State* end,
            Eigen::Matrix3Xd* pts) {
  start->setZero();
  end->setZero();
  start->col(0) = Eigen::Vector3d(0, 0, 2);
  end->col(0) = Eigen::Vector3d(40, 0, 2);
  pts->resize(3, 7);
  for (int i = 0; i < 7; ++i) pts->col(i) = Eigen::Vector3d(5.0 * (i + 1), (i % 2 ? 4.0 : -4.0), 2.0 + (i % 3));
}
}  // namespace

TEST(PlannerParams, LoadsTheConfig) {
  const PlannerParams p = params();
  EXPECT_GT(p.limits.v_max, 0.0);
  EXPECT_EQ(p.allocation.method, TimeAllocationParams::Method::Thesis);
  EXPECT_DOUBLE_EQ(p.gates.collision_radius, 0.15);
  EXPECT_LE(p.short_horizon.sample_interval, p.short_horizon.horizon);
}

TEST(PlannerParams, BadValuesNameFileKeyValue) {
  std::ifstream f(kConfig);
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  // The file `name` (its text) with `from` replaced by `to` is refused, naming the file and the key.
  auto expectError = [](const std::string& text, const std::string& name, const std::string& from,
                        const std::string& to, const std::string& key) {
    std::string bad = text;
    const size_t at = bad.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    bad.replace(at, from.size(), to);
    try {
      const YamlFile y = YamlFile::fromString(bad, name);
      PlannerParams::fromYaml(y);
      y.refuseUnknownKeys();  // as loadConfig reads a profile
      FAIL() << "accepted " << to;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(name), std::string::npos) << msg;
      EXPECT_NE(msg.find(key), std::string::npos) << msg;
    }
  };
  expectError(text, "planner_bad.yaml", "v_max: 12.0", "v_max: -3.0", "v_max");
  expectError(text, "planner_bad.yaml", "method: thesis", "method: fastest", "method");
  expectError(text, "planner_bad.yaml", "sample_interval: 0.1", "sample_interval: 2.0", "sample_interval");
  expectError(text, "planner_bad.yaml", "rate: 60.0", "rate: 10.0", "rate");
  expectError(text, "planner_bad.yaml", "a_max: 15.0", "a_max: .nan", "a_max");
  expectError(text, "planner_bad.yaml", "  yaw_rate_max: 3.0 ", "", "yaw_rate_max");  // missing key
  // The generalist profile's keys (optional elsewhere).
  std::ifstream g(std::string(DR_SOURCE_DIR) + "/config/profiles/generalist.yaml");
  const std::string gtext((std::istreambuf_iterator<char>(g)), std::istreambuf_iterator<char>());
  for (const auto& [from, to, key] : std::vector<std::array<std::string, 3>>{
           {"tilt_max_deg: 80.0", "tilt_max_deg: 5.0", "tilt_max_deg"},
           {"tilt_gate_deg: 75.0", "tilt_gate_deg: 85.0", "tilt_gate_deg"},  // above tilt_max_deg
           {"tilt_gate_distance: 2.0", "tilt_gate_distance: -1.0", "tilt_gate_distance"},
           {"v_unseen: 8.0", "v_unseen: .nan", "v_unseen"},
           {"look_ahead: 0.3", "look_ahead: -1.0", "look_ahead"},
           {"keep_timing: true", "keep_timing: often", "keep_timing"},
           {"exit_turn_deg: 60.0", "exit_turn_deg: 200.0", "exit_turn_deg"},
           {"entry_turn_deg: 75.0", "entry_turn_deg: 200.0", "entry_turn_deg"},
           {"entry_turn_deg: 75.0", "entry_turn_deg: .nan", "entry_turn_deg"},
           {"entry_distance: 1.0", "entry_distance: -1.0", "entry_distance"},
           {"merge_time: 0.3", "merge_time: .nan", "merge_time"},
           {"merge_time: 0.3", "merge_time: -0.3", "merge_time"},
           {"merge_time: 0.3", "merge_time: 1.5", "merge_time"},  // longer than the 1 s horizon
           {"drag_coefficient: 0.1", "drag_coefficient: -0.1", "drag_coefficient"},
           {"drag_coefficient: 0.1", "drag_coefficient: .nan", "drag_coefficient"},
           {"gaze: uncertain", "gaze: sometimes", "gaze"},
           {"gaze_min_distance: 3.0", "gaze_min_distance: -1.0", "gaze_min_distance"},
           {"free_crossings: true", "free_crossings: maybe", "free_crossings"},
           {"crossing_margin: 0.5", "crossing_margin: -0.5", "crossing_margin"},
           {"crossing_margin: 0.5", "crossing_margin: .nan", "crossing_margin"},
           {"crossing_min_height: 1.8", "crossing_min_height: -1.0", "crossing_min_height"},
           {"camera_vfov_deg: 70.0", "camera_vfov_deg: -70.0", "camera_vfov_deg"},
           {"unseen_view_margin_deg: 1.5", "unseen_view_margin_deg: 35.0", "unseen_view_margin_deg"},  // no view left
           {"unseen_view_margin_deg: 1.5", "unseen_view_margin_deg: .nan", "unseen_view_margin_deg"},
           // The minimum-time allocation's and settle_time's keys.
           {"method: min_time", "method: min_tim", "method"},
           {"min_time_effort_weight: 0.001", "min_time_effort_weight: -0.001", "min_time_effort_weight"},
           {"min_time_effort_weight: 0.001", "min_time_effort_weight: .nan", "min_time_effort_weight"},
           {"min_time_hold_uncertain: true", "min_time_hold_uncertain: sometimes", "min_time_hold_uncertain"},
           {"min_time_hold_uncertain: true", "min_time_hold_uncertain: true\n  min_time_margin: 1.5", "min_time_margin"},
           {"min_time_hold_uncertain: true", "min_time_hold_uncertain: true\n  min_time_iterations: 0", "min_time_iterations"},
           {"settle_time: 0.15", "settle_time: -0.15", "settle_time"},
           {"settle_time: 0.15", "settle_time: .nan", "settle_time"},
           {"settle_body_rate: 1.0", "settle_body_rate: -1.0", "settle_body_rate"},
           {"settle_body_rate: 1.0", "", "settle_body_rate"},  // settle_time without it: missing
           // An allocation that is not there: its method and its keys are refused, not ignored.
           {"method: min_time", "method: optimized", "method"},
           {"min_time_hold_uncertain: true", "min_time_hold_uncertain: true\n  smoothness_weight: 0.01", "smoothness_weight"},
           {"min_time_hold_uncertain: true", "min_time_hold_uncertain: true\n  limit_margin: 0.95", "limit_margin"},
           {"min_time_hold_uncertain: true", "min_time_hold_uncertain: true\n  penalty_weight: 1.0", "penalty_weight"},
           {"min_time_hold_uncertain: true", "min_time_hold_uncertain: true\n  max_solver_iterations: 60", "max_solver_iterations"},
           {"min_time_warm_start: true", "min_time_warm_start: maybe", "min_time_warm_start"},
           {"crossing_std_factor: 2.0", "crossing_std_factor: -1.0", "crossing_std_factor"},
           {"crossing_std_factor: 2.0", "crossing_std_factor: .nan", "crossing_std_factor"},
           {"v_unseen_near: 3.0", "v_unseen_near: -3.0", "v_unseen_near"},
           {"v_unseen_near: 3.0", "v_unseen_near: .nan", "v_unseen_near"},
           {"unseen_near_distance: 2.0", "unseen_near_distance: -2.0", "unseen_near_distance"},
           {"unseen_ramp_distance: 4.0", "unseen_ramp_distance: 0.0", "unseen_ramp_distance"}})
    expectError(gtext, "generalist_bad.yaml", from, to, key);
}

TEST(TimeAllocation, ThesisRespectsSpeedAndAcceleration) {
  const PlannerParams p = params();
  MinAccelerationSpline::State s, e;
  Eigen::Matrix3Xd pts;
  zigzag<2>(&s, &e, &pts);
  TimeAllocator<2> alloc(p.limits, p.allocation);
  Trajectory tr;
  const AllocationResult r = alloc.thesis(s, e, pts, &tr);
  ASSERT_TRUE(r.solved);
  EXPECT_TRUE(r.within_limits);
  EXPECT_GT(r.iterations, 1);  // nominal speed alone breaks the limits on this course
  const LimitReport rep = evaluateLimits(tr, 200, p.limits.drag_coefficient);  // denser than the allocation's samples
  EXPECT_LE(rep.max_speed, p.limits.v_max * 1.01);
  EXPECT_LE(rep.max_accel, p.limits.a_max * 1.01);
  // Same for minimum snap.
  MinSnapSpline::State s4, e4;
  zigzag<4>(&s4, &e4, &pts);
  TimeAllocator<4> alloc4(p.limits, p.allocation);
  ASSERT_TRUE(alloc4.thesis(s4, e4, pts, &tr).within_limits);
  const LimitReport rep4 = evaluateLimits(tr, 200, p.limits.drag_coefficient);
  EXPECT_LE(rep4.max_speed, p.limits.v_max * 1.01);
  EXPECT_LE(rep4.max_accel, p.limits.a_max * 1.01);
}

TEST(Yaw, FollowsVelocityUnwrappedAndRateLimited) {
  PlannerParams p = params();
  // Two laps of a circle (radius 5, 2 rad/s... speed 5 m/s): yaw must keep growing past pi.
  const int N = 40;
  const double R = 5.0, w = 0.6;
  Eigen::Matrix3Xd pts(3, N - 1);
  const double Tp = 4 * M_PI / w / N;
  for (int i = 1; i < N; ++i) {
    const double a = w * Tp * i;
    pts.col(i - 1) = Eigen::Vector3d(R * std::sin(a), R * (1 - std::cos(a)), 2);
  }
  MinSnapSpline::State s, e;
  s.setZero();
  e.setZero();
  s.col(0) = Eigen::Vector3d(0, 0, 2);
  s.col(1) = Eigen::Vector3d(R * w, 0, 0);
  e.col(0) = Eigen::Vector3d(0, 0, 2);
  e.col(1) = Eigen::Vector3d(R * w, 0, 0);
  MinSnapSpline sp;
  Trajectory tr;
  ASSERT_TRUE(sp.solve(s, e, pts, Eigen::VectorXd::Constant(N, Tp), &tr));
  assignYawFromVelocity(&tr, 0.0, p.yaw);
  double prev = tr.yaw(0.0), max_rate = 0.0;
  for (double t = 0.01; t <= tr.duration(); t += 0.01) {
    const double y = tr.yaw(t);
    EXPECT_LT(std::abs(y - prev), 0.1);  // no 2 pi jumps
    max_rate = std::max(max_rate, std::abs(tr.yaw(t, 1)));
    const Eigen::Vector3d v = tr.derivative(t, 1);
    EXPECT_LT(std::abs(wrapAngle(y - std::atan2(v.y(), v.x()))), 0.05) << t;  // eq. 6.2
    prev = y;
  }
  EXPECT_GT(tr.yaw(tr.duration()), 4 * M_PI - 0.1);  // unwrapped: two full turns
  EXPECT_LT(max_rate, p.yaw.yaw_rate_max * 1.1);

  // Look-ahead: the chord to the point L later on a circle leads the velocity by w L / 2.
  YawParams la = p.yaw;
  la.look_ahead = 0.5;
  assignYawFromVelocity(&tr, 0.0, la);
  for (double t = 2.0; t <= tr.duration() - 2.0; t += 0.25) {
    const Eigen::Vector3d v = tr.derivative(t, 1);
    EXPECT_NEAR(wrapAngle(tr.yaw(t) - std::atan2(v.y(), v.x())), w * la.look_ahead / 2, 0.03) << t;
  }

  // Rate limit: start facing backwards; the heading turns at most yaw_rate_max.
  assignYawFromVelocity(&tr, M_PI, p.yaw);
  for (double t = 0.0; t <= 0.5; t += 0.01) EXPECT_LT(std::abs(tr.yaw(t, 1)), p.yaw.yaw_rate_max * 1.1);
  EXPECT_NEAR(std::abs(wrapAngle(tr.yaw(0.5) - M_PI)), 0.5 * p.yaw.yaw_rate_max, 0.1 * p.yaw.yaw_rate_max);

  // Hovering: the last yaw is kept.
  MinSnapSpline::State h;
  h.setZero();
  h.col(0) = Eigen::Vector3d(1, 2, 3);
  Eigen::Matrix3Xd none(3, 0);
  ASSERT_TRUE(sp.solve(h, h, none, Eigen::VectorXd::Constant(1, 2.0), &tr));
  assignYawFromVelocity(&tr, 1.234, p.yaw);
  for (double t = 0.0; t <= 2.0; t += 0.1) EXPECT_NEAR(tr.yaw(t), 1.234, 1e-9);
}

TEST(Gates, FromCornersOfTheAlphaPilotCourse) {
  Eigen::Vector3d start;
  const auto gates = alphapilotGates(&start);
  ASSERT_EQ(gates.size(), 11u);
  EXPECT_EQ(gates[0].name, "Gate10");
  // Gate10: 1.8 m wide, 1.846 m high, plane y = 3.63, flown along +y from the start.
  EXPECT_NEAR(gates[0].half_width, 0.9, 1e-3);
  EXPECT_NEAR(gates[0].half_height, 0.923, 1e-3);
  EXPECT_GT(gates[0].normal.y(), 0.99);
  for (const auto& g : gates) EXPECT_TRUE(isValid(g)) << g.name;
}

TEST(LongHorizon, ThroughAllAlphaPilotGatesInsideTheOpenings) {
  const PlannerParams p = params();
  Eigen::Vector3d start;
  const auto gates = alphapilotGates(&start);
  LongHorizonPlanner planner(p);
  Trajectory tr;
  ASSERT_TRUE(planner.plan(stateAt(start, 5.0, M_PI / 2), gates, &tr));
  EXPECT_DOUBLE_EQ(tr.t0(), 5.0);
  EXPECT_EQ(tr.order(), 3);
  EXPECT_EQ(planner.waypoints().size(), 33u);  // 11 gates x (approach, centre, exit)
  EXPECT_TRUE(planner.lastAllocation().within_limits);
  EXPECT_LT((tr.position(5.0) - start).norm(), 1e-9);
  double t = tr.t0();
  for (const auto& g : gates) {
    const GateCrossing c = findCrossing(tr, g, t, tr.endTime());
    ASSERT_TRUE(c.crossed) << g.name;
    // The path passes the centre waypoint exactly; the 0.15 m sphere clears the frame.
    EXPECT_TRUE(c.inside(p.gates.collision_radius)) << g.name << " clearance " << c.clearance;
    EXPECT_LT(c.offset.norm(), 1e-6) << g.name;
    // Near-perpendicular crossing thanks to the approach / exit points.
    EXPECT_GT(tr.derivative(c.t, 1).normalized().dot(g.normal), 0.9) << g.name;
    t = c.t + 1e-3;
  }
  const LimitReport rep = evaluateLimits(tr, 100, p.limits.drag_coefficient);
  EXPECT_LE(rep.max_speed, p.limits.v_max * 1.01);
  EXPECT_LE(rep.max_accel, p.limits.a_max * 1.01);
  std::printf("AlphaPilot course: %.2f s, max speed %.2f m/s, max acc %.2f m/s^2\n", tr.duration(),
              rep.max_speed, rep.max_accel);
}

TEST(LongHorizon, DropsPassedWaypointsAndRejectsBadInput) {
  const PlannerParams p = params();
  Eigen::Vector3d start;
  const auto gates = alphapilotGates(&start);
  LongHorizonPlanner planner(p);
  Trajectory tr;
  // Just past Gate10's centre: its approach point and centre are behind.
  const Eigen::Vector3d past = gates[0].center + 0.3 * gates[0].normal;
  VehicleState s = stateAt(past, 0.0, M_PI / 2);
  s.v = 5.0 * gates[0].normal;
  ASSERT_TRUE(planner.plan(s, gates, &tr));
  EXPECT_EQ(planner.waypoints().size(), 31u);
  EXPECT_FALSE(planner.waypoints()[0].center);
  EXPECT_LT((tr.derivative(0.0, 1) - s.v).norm(), 1e-9);
  const uint64_t id = tr.id();
  s.p.x() = NAN;
  EXPECT_FALSE(planner.plan(s, gates, &tr));
  EXPECT_EQ(tr.id(), id);  // last good trajectory kept
  EXPECT_FALSE(planner.plan(stateAt(start), {}, &tr));
  auto bad = gates;
  bad[3].center.z() = INFINITY;
  EXPECT_FALSE(planner.plan(stateAt(start), bad, &tr));
}

TEST(ShortHorizon, StartsAtTheDroneStateAndEndsOnTheLongTrajectory) {
  const PlannerParams p = params();
  Eigen::Vector3d start;
  const auto gates = alphapilotGates(&start);
  LongHorizonPlanner lp(p);
  Trajectory lt;
  ASSERT_TRUE(lp.plan(stateAt(start, 0.0, M_PI / 2), gates, &lt));
  ShortHorizonPlanner sp(p);
  Trajectory st;
  // The drone 2 s into the race, a bit off the long trajectory.
  VehicleState s = stateAt(lt.position(2.0) + Eigen::Vector3d(0.1, -0.05, 0.08), 2.0, M_PI / 2);
  s.v = lt.derivative(2.0, 1) + Eigen::Vector3d(0.2, 0.1, 0.0);
  s.a = Eigen::Vector3d(0.5, -0.3, 0.2);
  ASSERT_TRUE(sp.update(lt, s, &st));
  EXPECT_NEAR(sp.progressTime(), 2.0, 0.05);
  EXPECT_DOUBLE_EQ(st.t0(), 2.0);
  EXPECT_EQ(st.order(), 7);
  EXPECT_EQ(st.pieces(), static_cast<int>(std::lround(p.short_horizon.horizon / p.short_horizon.sample_interval)));
  EXPECT_LT((st.position(2.0) - s.p).norm(), 1e-9);
  EXPECT_LT((st.derivative(2.0, 1) - s.v).norm(), 1e-9);
  EXPECT_LT((st.derivative(2.0, 2) - s.a).norm(), 1e-9);
  const double te = sp.progressTime() + p.short_horizon.horizon;
  for (int k = 0; k <= 2; ++k)
    EXPECT_LT((st.derivative(st.endTime(), k) - lt.derivative(te, k)).norm(), 1e-6 * (1 + lt.derivative(te, k).norm()));
  for (int i = 1; i < st.pieces(); ++i)  // waypoints sampled from the long trajectory every t_d
    EXPECT_LT((st.pieceDerivative(i, 0, 0) - lt.position(sp.progressTime() + i * p.short_horizon.sample_interval)).norm(), 1e-9);
  const FlatReference ref = st.reference(2.0);
  EXPECT_TRUE(isValid(ref));
  EXPECT_LT((ref.p - s.p).norm(), 1e-9);

  // Progress is tracked in a window: a later state moves t_c forward.
  s.t = 2.1;
  s.p = lt.position(2.1);
  ASSERT_TRUE(sp.update(lt, s, &st));
  EXPECT_NEAR(sp.progressTime(), 2.1, 0.02);
  // A replaced long trajectory (new id, starting at the drone) resets the search.
  Trajectory lt2;
  ASSERT_TRUE(lp.plan(s, gates, &lt2));
  ASSERT_NE(lt2.id(), lt.id());
  ASSERT_TRUE(sp.update(lt2, s, &st));
  EXPECT_NEAR(sp.progressTime(), lt2.t0(), 0.02);
  // Invalid state: nothing new.
  s.v.x() = NAN;
  const uint64_t id = st.id();
  EXPECT_FALSE(sp.update(lt2, s, &st));
  EXPECT_EQ(st.id(), id);
}

// A start off the long trajectory (0.3 m low and sinking at 1 m/s relative to it): without the merge the
// first waypoint, on the long trajectory 0.1 s later, asks for five times the planner's thrust limit;
// the merge (0.3 s, the default profile's) asks for well under half of that, passes the waypoints past
// merge_time exactly, and still ends on the long trajectory.
TEST(ShortHorizon, MergeFromAStartOffTheTrajectoryAsksForLessThrust) {
  PlannerParams p = params();
  Eigen::Vector3d start;
  const auto gates = alphapilotGates(&start);
  LongHorizonPlanner lp(p);
  Trajectory lt;
  ASSERT_TRUE(lp.plan(stateAt(start, 0.0, M_PI / 2), gates, &lt));
  VehicleState s = stateAt(lt.position(3.0) + Eigen::Vector3d(0, 0, -0.3), 3.0, M_PI / 2);
  s.v = lt.derivative(3.0, 1) + Eigen::Vector3d(0, 0, -1.0);
  s.a = lt.derivative(3.0, 2);
  auto peakThrustAccel = [](const Trajectory& tr, double t0, double t1) {
    double peak = 0.0;
    for (double t = t0; t <= t1; t += 0.002) peak = std::max(peak, (tr.derivative(t, 2) + Eigen::Vector3d(0, 0, 9.81)).norm());
    return peak;
  };
  const double limit = p.limits.thrust_accel_max;  // 30 m/s^2 in config/profiles/thesis_normal.yaml
  std::array<double, 2> peak{};
  for (int merged = 0; merged < 2; ++merged) {
    p.short_horizon.merge_time = merged ? 0.3 : 0.0;
    ShortHorizonPlanner sp(p);
    Trajectory st;
    ASSERT_TRUE(sp.update(lt, s, &st));
    EXPECT_LT((st.position(3.0) - s.p).norm(), 1e-9);
    EXPECT_LT((st.derivative(3.0, 1) - s.v).norm(), 1e-9);
    const double te = sp.progressTime() + p.short_horizon.horizon;
    EXPECT_LT((st.position(st.endTime()) - lt.position(te)).norm(), 1e-6);
    const double dt = p.short_horizon.sample_interval;
    for (int i = 1; i < st.pieces(); ++i)
      if (i * dt >= p.short_horizon.merge_time - 1e-9)  // past the merge: on the long trajectory
        EXPECT_LT((st.pieceDerivative(i, 0, 0) - lt.position(sp.progressTime() + i * dt)).norm(), 1e-9) << i;
    peak[merged] = peakThrustAccel(st, 3.0, st.endTime());
  }
  // Measured: the long trajectory itself 12 m/s^2 there; 159 m/s^2 without the merge, 59 with it.
  EXPECT_LT(peakThrustAccel(lt, 3.0, 4.0), limit);
  EXPECT_GT(peak[0], 3.0 * limit);  // the thesis's short horizon from this start
  EXPECT_LT(peak[1], 0.5 * peak[0]);
}

TEST(GateSequencer, AdvancesOnlyOnARealCrossing) {
  GateWaypoint g;
  g.name = "G";
  g.center = Eigen::Vector3d(10, 0, 2);
  g.normal = Eigen::Vector3d::UnitX();
  g.half_width = g.half_height = 0.9;
  GateWaypoint g2 = g;
  g2.center.x() = 20;
  GateSequencer seq(0.3);
  seq.setGates({g, g2});
  // Approaching without crossing.
  for (double x = 5; x < 9.99; x += 0.5) EXPECT_FALSE(seq.update({x, 0, 2}));
  // Crossing the plane outside the opening (2 m to the side): no.
  EXPECT_FALSE(seq.update({9.9, 2.0, 2}));
  EXPECT_FALSE(seq.update({10.1, 2.0, 2}));
  EXPECT_EQ(seq.nextIndex(), 0);
  // Backwards through the opening: no.
  EXPECT_FALSE(seq.update({10.1, 0.0, 2}));
  EXPECT_FALSE(seq.update({9.9, 0.0, 2}));
  EXPECT_EQ(seq.nextIndex(), 0);
  // Through the opening (inside margin: 1.1 m off centre < 0.9 + 0.3): yes.
  EXPECT_TRUE(seq.update({10.1, 1.1, 2}));
  EXPECT_EQ(seq.nextIndex(), 1);
  EXPECT_EQ(seq.remaining().size(), 1u);
  // Passing the next gate's plane far above: no. NaN ignored.
  EXPECT_FALSE(seq.update({19.9, 0, 6}));
  EXPECT_FALSE(seq.update({20.1, 0, 6}));
  EXPECT_FALSE(seq.update({NAN, 0, 2}));
  EXPECT_FALSE(seq.update({19.9, 0, 2}));
  EXPECT_TRUE(seq.update({20.1, 0, 2}));
  EXPECT_TRUE(seq.finished());
  EXPECT_TRUE(seq.remaining().empty());
}

namespace {
const std::string kGeneralist = std::string(DR_SOURCE_DIR) + "/config/profiles/generalist.yaml";

// The long plan from rest at the AlphaPilot start (facing +y) through g, and the time it crosses gate i.
Trajectory planFromRest(const PlannerParams& p, const Eigen::Vector3d& start, const std::vector<GateWaypoint>& g) {
  LongHorizonPlanner planner(p);
  Trajectory tr;
  EXPECT_TRUE(planner.plan(stateAt(start, 0.0, M_PI / 2), g, &tr));
  return tr;
}
double crossingTime(const Trajectory& tr, const std::vector<GateWaypoint>& g, int i) {
  double t = 0.0;
  for (int k = 0; k <= i; ++k) t = findCrossing(tr, g[k], t + 1e-3, tr.endTime()).t;
  return t;
}

// Largest angle of a + g z from world z on dense samples, deg.
double maxTiltDeg(const Trajectory& tr) {
  double m = 0.0;
  for (double t = tr.t0(); t <= tr.endTime(); t += 0.002) {
    const Eigen::Vector3d f = tr.derivative(t, 2) + Eigen::Vector3d(0, 0, kGravity);
    m = std::max(m, std::acos(std::clamp(f.z() / f.norm(), -1.0, 1.0)) * 180.0 / M_PI);
  }
  return m;
}
}  // namespace

TEST(TimeAllocation, AllLimitsHoldThrustTiltAndBodyRate) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  MinAccelerationSpline::State s, e;
  Eigen::Matrix3Xd pts;
  zigzag<2>(&s, &e, &pts);
  p.limits.tilt_max_deg = 45.0;
  p.limits.roll_pitch_rate_max = 3.0;
  p.limits.drag_coefficient = 0.0;  // the limits of a + g z (drag: DragCountsInThrustTiltAndTheAllocation)
  p.allocation.all_limits = false;
  Trajectory loose, strict;
  TimeAllocator<2>(p.limits, p.allocation).thesis(s, e, pts, &loose);
  p.allocation.all_limits = true;
  const AllocationResult r = TimeAllocator<2>(p.limits, p.allocation).thesis(s, e, pts, &strict);
  ASSERT_TRUE(r.solved);
  EXPECT_TRUE(r.within_limits);
  // Speed and acceleration alone leave the zig-zag steeper and faster-turning than these limits.
  EXPECT_GT(maxTiltDeg(loose), 50.0);
  EXPECT_GT(evaluateLimits(loose, 200, 0.0).max_body_rate, 3.3);
  const LimitReport rep = evaluateLimits(strict, 200, 0.0);
  EXPECT_LE(maxTiltDeg(strict), 45.0 * 1.02);
  EXPECT_LE(rep.max_body_rate, 3.0 * 1.03);
  EXPECT_LE(rep.max_thrust_accel, p.limits.thrust_accel_max * 1.01);
  EXPECT_GT(strict.duration(), loose.duration());
}

TEST(TimeAllocation, TighteningShortensThePlanWithinEveryLimit) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  Eigen::Vector3d start;
  const auto gates = alphapilotGates(&start);
  MinAccelerationSpline::State s, e;
  s << start, Eigen::Vector3d::Zero();  // from rest, as a race starts
  e << gates.back().center, 3.0 * gates.back().normal;
  Eigen::Matrix3Xd pts(3, static_cast<int>(gates.size()) - 1);
  for (int i = 0; i + 1 < static_cast<int>(gates.size()); ++i) pts.col(i) = gates[i].center;
  Trajectory plain, tight;
  p.allocation.tighten_passes = 0;  // the thesis's allocation
  ASSERT_TRUE(TimeAllocator<2>(p.limits, p.allocation).thesis(s, e, pts, &plain).within_limits);
  p.allocation.tighten_passes = 3;
  const AllocationResult r = TimeAllocator<2>(p.limits, p.allocation).thesis(s, e, pts, &tight);
  ASSERT_TRUE(r.within_limits);
  std::printf("from rest through the AlphaPilot gates: %.2f s, tightened %.2f s\n", plain.duration(), tight.duration());
  EXPECT_LT(tight.duration(), 0.95 * plain.duration());  // the thesis allocation leaves ~10 % on the table here
  const LimitReport rep = evaluateLimits(tight, 200, p.limits.drag_coefficient);  // what the allocator enforces
  EXPECT_LE(rep.max_speed, p.limits.v_max * 1.02);
  EXPECT_LE(rep.max_accel, p.limits.a_max * 1.03);
  EXPECT_LE(rep.max_thrust_accel, p.limits.thrust_accel_max * 1.02);
  EXPECT_LE(rep.max_body_rate, p.limits.roll_pitch_rate_max * 1.05);
  EXPECT_LE(rep.max_tilt_deg, p.limits.tilt_max_deg * 1.02);
  // A piece into a gate not yet seen (capped at v_unseen) keeps its time; the one before it is tightened, and
  // the capped piece's approach still meets the cap.
  Eigen::VectorXd vcap = Eigen::VectorXd::Constant(pts.cols() + 1, 1e300);
  vcap[4] = p.limits.v_unseen;
  Trajectory plain_c, tight_c;
  p.allocation.tighten_passes = 0;
  TimeAllocator<2>(p.limits, p.allocation).thesis(s, e, pts, &plain_c, 0.0, nullptr, &vcap);
  p.allocation.tighten_passes = 3;
  ASSERT_TRUE(TimeAllocator<2>(p.limits, p.allocation).thesis(s, e, pts, &tight_c, 0.0, nullptr, &vcap).within_limits);
  EXPECT_EQ(tight_c.durations()[4], plain_c.durations()[4]);
  EXPECT_LT(tight_c.durations()[3], plain_c.durations()[3]);
  EXPECT_LT(tight_c.duration(), plain_c.duration());
  const double T4 = tight_c.durations()[4];
  for (int k = 0; k <= 100; ++k) {
    const double u = 0.5 * T4 * (1.0 + k / 100.0);  // the capped piece's second half
    EXPECT_LE(tight_c.pieceDerivative(4, u, 1).norm(), p.limits.v_unseen * 1.02) << "at " << u << " s of " << T4;
  }
  // The cap is met by the pieces at that gate (the per-piece rule lengthens a capped piece and the one after
  // it), not by slowing the whole plan: pieces far from it keep the uncapped allocation's time.
  std::printf("capped piece 4: %.2f s (uncapped %.2f s); piece 9: %.3f s (uncapped %.3f s)\n", plain_c.duration(),
              plain.duration(), plain_c.durations()[9], plain.durations()[9]);
  EXPECT_LT(plain_c.duration(), plain.duration() + 3.0);
  EXPECT_NEAR(plain_c.durations()[9], plain.durations()[9], 0.02 * plain.durations()[9]);
}

TEST(LongHorizon, KeptTimingReplansAreThePreviousPlansTail) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  p.limits.v_unseen = 0.0;
  Eigen::Vector3d start;
  const auto gates = alphapilotGates(&start);
  for (bool keep : {true, false}) {
    p.long_horizon.keep_timing = keep;
    LongHorizonPlanner planner(p);
    Trajectory first, again;
    ASSERT_TRUE(planner.plan(stateAt(start, 0.0, M_PI / 2), gates, &first));
    // On the plan (replanStart from it), 0.3 s after the second gate.
    const double tr = findCrossing(first, gates[1], 0.0, first.endTime()).t + 0.3;
    ASSERT_GT(tr, 1.0);
    bool from_previous = false;
    const VehicleState s = replanStart(first, stateAt(first.position(tr), tr, M_PI / 2), 1.0, &from_previous);
    ASSERT_TRUE(from_previous);
    std::vector<GateWaypoint> rest(gates.begin() + 2, gates.end());
    ASSERT_TRUE(planner.plan(s, rest, &again, 2, from_previous));
    double worst = 0.0;
    for (double t = tr; t < first.endTime(); t += 0.05) worst = std::max(worst, (again.position(t) - first.position(t)).norm());
    if (keep) {
      EXPECT_TRUE(planner.lastPlanKeptTiming());
      EXPECT_NEAR(again.endTime(), first.endTime(), 1e-6);
      EXPECT_LT(worst, 1e-5);  // the same trajectory: no re-timing at 60 Hz
      // A late view moves the gate the drone flies to by 0.4 m in its plane, its old crossing still inside the
      // new opening by the margin: the crossing stays where it is in the world, and so does the plan.
      {
        std::vector<GateWaypoint> nudged = rest;
        const Eigen::Vector3d crossing = planner.waypoints().front().p, wa = gateWidthAxis(rest[0]);
        const double side = (crossing - rest[0].center).dot(wa) >= 0.0 ? 1.0 : -1.0;
        nudged[0].center += 0.4 * side * wa;
        Trajectory same;
        ASSERT_TRUE(planner.plan(s, nudged, &same, 2, true));
        EXPECT_TRUE(planner.lastPlanKeptTiming());
        EXPECT_LT((planner.waypoints().front().p - crossing).norm(), 1e-9);
        double moved = 0.0;
        for (double t = tr; t < first.endTime(); t += 0.05) moved = std::max(moved, (same.position(t) - first.position(t)).norm());
        EXPECT_LT(moved, 1e-5);
        // Its plane estimated 0.1 m on along its normal as well: still the same crossing and the same plan (the
        // path through the old point still pierces the new plane inside the opening, and a move near the gate
        // asks for accelerations no thrust has).
        nudged[0].center += 0.1 * rest[0].normal;
        ASSERT_TRUE(planner.plan(s, nudged, &same, 2, true));
        EXPECT_TRUE(planner.lastPlanKeptTiming());
        EXPECT_LT((planner.waypoints().front().p - crossing).norm(), 1e-9);
        moved = 0.0;
        for (double t = tr; t < first.endTime(); t += 0.05) moved = std::max(moved, (same.position(t) - first.position(t)).norm());
        EXPECT_LT(moved, 1e-5);
        EXPECT_GE(findCrossing(same, nudged[0], tr, same.endTime()).clearance, p.gates.crossing_margin - 0.05);
        // Moved 1.5 m the other way, the old point is outside the opening: the crossing follows the gate.
        nudged[0].center = rest[0].center - 1.5 * side * wa;
        ASSERT_TRUE(planner.plan(s, nudged, &same, 2, true));
        const double u = (planner.waypoints().front().p - nudged[0].center).dot(wa);
        EXPECT_LE(std::abs(u), rest[0].half_width - p.gates.crossing_margin + 1e-6);
        ASSERT_TRUE(planner.plan(s, rest, &again, 2, true));  // back to the gates the test goes on with
      }
      // A gate moved by 1 m: allocated anew, and the plan goes through the new place (free crossings: inside
      // its opening by the margin, so at least 1 m - (half height - margin) from the old centre's height).
      const GateWaypoint old = rest[3];
      rest[3].center += Eigen::Vector3d(0.0, 0.0, 1.0);
      ASSERT_TRUE(planner.plan(s, rest, &again, 2, true));
      EXPECT_FALSE(planner.lastPlanKeptTiming());
      const GateCrossing c = findCrossing(again, rest[3], tr, again.endTime());
      EXPECT_GE(c.clearance, p.gates.crossing_margin - 1e-6);
      EXPECT_GT(findCrossing(again, old, tr, again.endTime()).offset.y(), 1.0 - old.half_height + p.gates.crossing_margin - 1e-6);
    } else {
      EXPECT_FALSE(planner.lastPlanKeptTiming());
      EXPECT_GT(worst, 0.03);  // allocated anew from the state: the plan moves under the drone
    }
  }
}

// long_horizon.settle_time: 0.08 s before the drone reaches a gate, the gate after it turns certain (its
// approach no longer capped at v_unseen). Re-timed at once, the short rest of the piece the drone is on bends
// beyond the body-rate limit; with settle_time the re-allocation waits until the drone is past that gate,
// the plan keeping the last times meanwhile, and then it is made.
TEST(LongHorizon, SettleTimePutsOffARetimingThatBendsThePieceTheDroneIsOn) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  p.long_horizon.keep_timing = true;
  // The thesis allocation (the minimum-time one penalises the first piece's body rate and keeps this case
  // within the limit by itself; on the slalom train tracks it does not always).
  p.allocation.method = TimeAllocationParams::Method::Thesis;
  Eigen::Vector3d start;
  auto gates = alphapilotGates(&start);
  for (auto& g : gates) g.uncertainty = 0.0;
  gates[3].uncertainty = 1.5;  // not yet seen
  const double drag = p.limits.drag_coefficient;
  auto firstPieceRate = [&](const Trajectory& tr) { return evaluateLimits(tr, 64, drag, 1).max_body_rate; };
  double worst_without = 0.0;
  for (double settle : {0.0, 0.15}) {
    p.long_horizon.settle_time = settle;
    p.long_horizon.settle_body_rate = 1.0;
    LongHorizonPlanner planner(p);
    Trajectory first;
    ASSERT_TRUE(planner.plan(stateAt(start, 0.0, M_PI / 2), gates, &first));
    // The arrival at gate 2's centre waypoint.
    double t_gate = -1.0, t = first.t0();
    for (size_t i = 0; i < planner.waypoints().size(); ++i) {
      t += first.durations()[i];
      if (planner.waypoints()[i].gate == 2 && planner.waypoints()[i].center) t_gate = t;
    }
    ASSERT_GT(t_gate, 1.0);
    std::vector<GateWaypoint> rest(gates.begin() + 2, gates.end());
    rest[1].uncertainty = 0.0;  // gate 3 seen
    Trajectory before, after;
    const double t1 = t_gate - 0.08;
    bool from_previous = false;
    const VehicleState s1 = replanStart(first, stateAt(first.position(t1), t1, M_PI / 2), 1.0, &from_previous);
    ASSERT_TRUE(from_previous);
    ASSERT_TRUE(planner.plan(s1, rest, &before, 2, true));
    const double rate = firstPieceRate(before);
    std::printf("settle_time %.2f: first piece's body rate %.1f rad/s (limit %.1f), timing kept %d\n", settle, rate,
                p.limits.roll_pitch_rate_max, planner.lastPlanKeptTiming());
    if (settle == 0.0) {
      EXPECT_FALSE(planner.lastPlanKeptTiming());
      worst_without = rate;
      continue;
    }
    EXPECT_TRUE(planner.lastPlanKeptTiming());  // put off
    EXPECT_LE(rate, p.limits.roll_pitch_rate_max * 1.01);
    EXPECT_NEAR(before.endTime(), first.endTime(), 1e-6);  // the last plan's times
    // Past gate 2 (its waypoint dropped): the re-allocation is made, and the capped approach is gone.
    const double t2 = t_gate + 0.05;
    const VehicleState s2 = replanStart(before, stateAt(before.position(t2), t2, M_PI / 2), 1.0, &from_previous);
    ASSERT_TRUE(from_previous);
    std::vector<GateWaypoint> rest3(gates.begin() + 3, gates.end());
    rest3[0].uncertainty = 0.0;
    ASSERT_TRUE(planner.plan(s2, rest3, &after, 3, true));
    EXPECT_FALSE(planner.lastPlanKeptTiming());
    EXPECT_LT(after.endTime(), before.endTime() - 0.05);
  }
  // The case is one the rule is for: re-timed at once, the piece bends beyond the limit.
  EXPECT_GT(worst_without, 1.5 * p.limits.roll_pitch_rate_max);
}

// min_time_warm_start: a re-allocation (here: gate 3 seen, 1 s into the race) starts from the last plan's
// durations and crossings, so it needs fewer iterations than one from the thesis durations, to a plan as fast
// (within 1 %) and within every limit.
TEST(LongHorizon, WarmStartReallocatesFromTheLastPlanInFewerIterations) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  ASSERT_EQ(p.allocation.method, TimeAllocationParams::Method::MinTime);
  // Without the tilt near waypoints, which only the min-time allocation keeps: with it the cold re-allocation here
  // is not kept against the thesis plan, which does not keep that tilt, and the thesis plan is flown.
  p.limits.tilt_gate_deg = 0.0;
  Eigen::Vector3d start;
  auto gates = alphapilotGates(&start);
  for (auto& g : gates) g.uncertainty = 0.0;
  gates[3].uncertainty = 1.5;  // not yet seen
  int iterations[2] = {0, 0};
  double ends[2] = {0, 0};
  for (int warm = 0; warm < 2; ++warm) {
    p.allocation.min_time_warm_start = warm == 1;
    LongHorizonPlanner planner(p);
    Trajectory first, second;
    ASSERT_TRUE(planner.plan(stateAt(start, 0.0, M_PI / 2), gates, &first));
    ASSERT_TRUE(planner.lastAllocation().min_time_used);
    std::vector<GateWaypoint> seen = gates;
    seen[3].uncertainty = 0.0;
    bool from_previous = false;
    const double t1 = 1.0;
    const VehicleState s1 = replanStart(first, stateAt(first.position(t1), t1, M_PI / 2), 1.0, &from_previous);
    ASSERT_TRUE(from_previous);
    ASSERT_TRUE(planner.plan(s1, seen, &second, 0, true));
    EXPECT_FALSE(planner.lastPlanKeptTiming());  // a gate turned certain: allocated anew
    ASSERT_TRUE(planner.lastAllocation().min_time_used) << warm;
    EXPECT_TRUE(planner.lastAllocation().within_limits) << warm;
    iterations[warm] = planner.lastAllocation().iterations;
    ends[warm] = second.endTime();
  }
  std::printf("re-allocation: %d iterations from the thesis durations (end %.3f s), %d from the last plan (%.3f s)\n",
              iterations[0], ends[0], iterations[1], ends[1]);
  EXPECT_LT(iterations[1], iterations[0]);
  EXPECT_LT(ends[1], ends[0] * 1.01);
}

TEST(LongHorizon, UnseenGatesAreApproachedAtVUnseen) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  Eigen::Vector3d start;
  auto gates = alphapilotGates(&start);
  auto speedAt = [&](const std::vector<GateWaypoint>& g, int i) {
    const Trajectory tr = planFromRest(p, start, g);
    return tr.derivative(crossingTime(tr, g, i), 1).norm();
  };
  const double seen = speedAt(gates, 4);
  gates[4].uncertainty = 1.5;
  const double unseen = speedAt(gates, 4);
  EXPECT_GT(seen, p.limits.v_unseen * 1.2);
  EXPECT_LE(unseen, p.limits.v_unseen * 1.01);
  // The tracker refuses an uncertainty that is not a number (the node drops that estimate with a message).
  std::vector<std::string> names;
  std::vector<LongHorizonTracker::Corners> corners;
  for (const auto& g : gates) {
    names.push_back(g.name);
    const Eigen::Vector3d wa = gateWidthAxis(g) * g.half_width, ha = gateHeightAxis(g) * g.half_height;
    corners.push_back({g.center + wa + ha, g.center - wa + ha, g.center - wa - ha, g.center + wa - ha});
  }
  LongHorizonTracker tracker(p, names, corners);
  EXPECT_TRUE(tracker.setGateCorners(0, corners[0], 0.1));
  EXPECT_FALSE(tracker.setGateCorners(0, corners[0], NAN));
  EXPECT_FALSE(tracker.setGateCorners(0, corners[0], -1.0));
}

// Near an uncertain gate the cap falls (limits.v_unseen_near): 6 m and farther it is v_unseen's, at 2 m
// v_unseen_near, linear between in steps of 0.5 m/s. A drone at 8 m/s 4 m before a gate it has not found is
// planned through it at that distance's cap; without the near cap at more.
TEST(LongHorizon, AGateNotFoundNearbyIsApproachedSlower) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  const DynamicLimits& l = p.limits;
  ASSERT_GT(l.v_unseen_near, 0.0);
  const double far = l.unseenSpeed(), d0 = l.unseen_near_distance, d1 = d0 + l.unseen_ramp_distance;
  EXPECT_EQ(l.unseenSpeed(d1 + 5.0), far);
  EXPECT_EQ(l.unseenSpeed(d1), far);
  EXPECT_EQ(l.unseenSpeed(d0), l.v_unseen_near);
  EXPECT_EQ(l.unseenSpeed(0.0), l.v_unseen_near);
  const double mid = l.unseenSpeed(0.5 * (d0 + d1));
  EXPECT_GT(mid, l.v_unseen_near);
  EXPECT_LT(mid, far);
  EXPECT_EQ(mid, 0.5 * std::ceil(mid / 0.5));
  auto crossingSpeed = [&](const PlannerParams& q) {
    std::vector<GateWaypoint> gates(2);
    gates[0].name = "A", gates[0].center = Eigen::Vector3d(4, 0, 3), gates[0].uncertainty = 1.5;
    gates[1].name = "B", gates[1].center = Eigen::Vector3d(30, 0, 3);
    for (GateWaypoint& g : gates) g.normal = Eigen::Vector3d::UnitX(), g.half_width = g.half_height = 1.0;
    VehicleState s = stateAt(Eigen::Vector3d(0, 0, 3));
    s.v = Eigen::Vector3d(8, 0, 0);
    LongHorizonPlanner planner(q);
    Trajectory tr;
    EXPECT_TRUE(planner.plan(s, gates, &tr));
    return tr.derivative(findCrossing(tr, gates[0], tr.t0(), tr.endTime()).t, 1).norm();
  };
  EXPECT_LE(crossingSpeed(p), l.unseenSpeed(4.0) * 1.01);
  PlannerParams off = p;
  off.limits.v_unseen_near = 0.0;
  EXPECT_GT(crossingSpeed(off), l.unseenSpeed(4.0) + 1.0);
}

// The approach to an uncertain gate is slow enough for the camera to see it: at the capped speed the drag's
// steady tilt is half the vertical field of view minus the margin, whatever v_unseen says.
TEST(LongHorizon, UnseenApproachKeepsTheGateInTheCamerasView) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  p.limits.v_unseen = 15.0;  // a profile that would blind the camera
  const double c = p.limits.drag_coefficient, v_fov = p.limits.unseenSpeed();
  ASSERT_GT(c, 0.0);
  EXPECT_NEAR(std::atan(c * v_fov * v_fov / kGravity) * 180.0 / M_PI,
              0.5 * p.limits.camera_vfov_deg - p.limits.unseen_view_margin_deg, 1e-9);
  EXPECT_LT(v_fov, 9.0);  // FlightGoggles' camera and drag: about 8 m/s
  Eigen::Vector3d start;
  auto gates = alphapilotGates(&start);
  gates[4].uncertainty = 1.5;
  auto approach = [&](const PlannerParams& q) {
    const Trajectory tr = planFromRest(q, start, gates);
    return tr.derivative(crossingTime(tr, gates, 4), 1).norm();
  };
  EXPECT_LE(approach(p), v_fov * 1.01);
  PlannerParams blind = p;
  blind.limits.camera_vfov_deg = 0.0;  // no field-of-view cap: v_unseen alone
  EXPECT_DOUBLE_EQ(blind.limits.unseenSpeed(), 15.0);
  EXPECT_GT(approach(blind), v_fov * 1.2);
  p.limits.v_unseen = 0.0;  // the rule off: no cap at all
  EXPECT_DOUBLE_EQ(p.limits.unseenSpeed(), 0.0);
}

TEST(Gates, ExitPointsOnlyWhereTheRaceTurnsSharply) {
  GateWaypoint a, b, c;
  a.center = {0, 0, 2};
  b.center = {10, 1, 2};  // 6 deg off a's normal
  c.center = {10, -4, 2};  // 90 deg off b's normal
  for (auto* g : {&a, &b, &c}) {
    g->normal = Eigen::Vector3d::UnitX();
    g->half_width = g->half_height = 0.8;
  }
  const auto w = gateWaypoints({a, b, c}, 0.0, 1.0, 60.0);
  ASSERT_EQ(w.size(), 4u);  // a, b, b's exit, c
  EXPECT_EQ(w[2].gate, 1);
  EXPECT_FALSE(w[2].center);
  EXPECT_LT((w[2].p - Eigen::Vector3d(11, 1, 2)).norm(), 1e-12);
  EXPECT_EQ(gateWaypoints({a, b, c}, 0.0).size(), 3u);  // off by default
}

TEST(Gates, EntryPointsWhereTheRaceTurnsIntoAGate) {
  GateWaypoint a, b, c;
  a.center = {0, 0, 2};   // straight ahead of the start
  b.center = {0, 7, 2};   // beside a, flown back: a hairpin, arriving 90 deg off b's normal
  c.center = {-9, 7.5, 2};  // straight on from b
  a.normal = Eigen::Vector3d::UnitX();
  b.normal = c.normal = -Eigen::Vector3d::UnitX();
  std::vector<GateWaypoint> g = {a, b, c};
  markEntries(&g, Eigen::Vector3d(-6, 0, 2), 60.0);
  EXPECT_FALSE(g[0].entry);
  EXPECT_TRUE(g[1].entry);
  EXPECT_FALSE(g[2].entry);
  const auto w = gateWaypoints(g, 0.0, 1.0, 60.0, 1.0);  // a, a's exit (b is 90 deg off a's normal), b's entry, b, c
  ASSERT_EQ(w.size(), 5u);
  EXPECT_EQ(w[2].gate, 1);
  EXPECT_FALSE(w[2].center);
  EXPECT_LT((w[2].p - Eigen::Vector3d(1, 7, 2)).norm(), 1e-12);
  markEntries(&g, Eigen::Vector3d(-6, 0, 2), 180.0);  // off
  EXPECT_FALSE(g[1].entry);
}

// A hairpin into a gate: with the entry point the planned path crosses the frame's depth (bar 0.2 m, the
// drone's sphere 0.15 m on either side of the plane) inside the opening with room for the sphere; without it
// the path curves through the plane and leaves less room there.
TEST(LongHorizon, EntryPointKeepsAHairpinInsideTheFrame) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  const Eigen::Vector3d start(-6, 0, 2);
  std::vector<GateWaypoint> gates(3);
  gates[0].center = {0, 0, 2};
  gates[1].center = {0, 7, 2};
  gates[2].center = {-9, 7.5, 2.5};
  for (auto& g : gates) {
    g.normal = -Eigen::Vector3d::UnitX();
    g.half_width = g.half_height = 0.9;
  }
  gates[0].normal = Eigen::Vector3d::UnitX();
  auto room = [&](double entry_turn_deg) {  // least room left around the path inside gate 1's frame depth
    PlannerParams q = p;
    q.gates.entry_turn_deg = entry_turn_deg;
    std::vector<GateWaypoint> g = gates;
    markEntries(&g, start, entry_turn_deg);
    const Trajectory tr = planFromRest(q, start, g);
    return roomInsideFrame(tr, g[1], tr.t0());
  };
  const double with = room(60.0), without = room(180.0);
  EXPECT_GE(with, 0.15 + 0.2);  // the sphere and a margin
  EXPECT_GT(with, without + 0.1);
}

// gates.crossing_depth: a gate passed more obliquely than crossing_oblique_deg is crossed farther from its edges.
// The drone at 9 m/s along +y, 8 m before a gate that faces +x (entry points off): the plan crosses it about 66-69
// deg from its normal. The room around the path inside the frame's depth (0.1 m either side, and the 0.15 m sphere).
TEST(LongHorizon, AnObliquePassGetsTheMarginItsAngleNeeds) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  p.gates.entry_turn_deg = 180.0;
  std::vector<GateWaypoint> gates(2);
  gates[0].center = {0, 0, 2}, gates[0].normal = Eigen::Vector3d::UnitX();
  gates[1].center = {8, 4, 2}, gates[1].normal = Eigen::Vector3d::UnitX();
  for (auto& g : gates) g.half_width = g.half_height = 1.0;
  auto pass = [&](double depth, double* angle) {  // least room inside gate 0's frame depth; the crossing's angle
    PlannerParams q = p;
    q.gates.crossing_depth = depth;
    LongHorizonPlanner planner(q);
    Trajectory tr;
    VehicleState s = stateAt(Eigen::Vector3d(0, -8, 2), 0.0, M_PI / 2);
    s.v = Eigen::Vector3d(0, 9, 0);
    EXPECT_TRUE(planner.plan(s, gates, &tr));
    EXPECT_TRUE(planner.plan(s, gates, &tr));  // from the last plan's velocity there
    const GateWaypoint& b = gates[0];
    const GateCrossing c = findCrossing(tr, b, tr.t0(), tr.endTime());
    EXPECT_TRUE(c.crossed);
    const Eigen::Vector3d v = tr.derivative(c.t, 1);
    *angle = std::atan2(std::abs(v.dot(gateWidthAxis(b))), v.dot(b.normal)) * 180.0 / M_PI;
    return roomInsideFrame(tr, b, c.t - 0.5);
  };
  double angle_with = 0.0, angle_without = 0.0;
  const double with = pass(0.1, &angle_with), without = pass(0.0, &angle_without);
  std::printf("oblique pass: %.1f deg, room %.3f m; without the rule %.1f deg, room %.3f m\n", angle_with, with,
              angle_without, without);
  EXPECT_GT(angle_without, 60.0);
  EXPECT_LT(without, 0.0);        // without it the path leaves the opening inside the frame's depth: a bar is hit
  EXPECT_GE(with, 0.15 + 0.1);    // with it the sphere and 0.1 m of tracking error stay clear
}

// FlightGoggles' drag (a_drag = -c |v| v) is what the rotors must also supply: at a steady 15 m/s the
// thrust is |(c v^2, 0, g)| = 24.6 m/s^2, tilted 66 deg, where the drag-free figures say 9.81 and 0 deg.
TEST(TimeAllocation, DragCountsInThrustTiltAndTheAllocation) {
  MinAccelerationSpline::State s, e;
  s << Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(15, 0, 0);
  e << Eigen::Vector3d(30, 0, 2), Eigen::Vector3d(15, 0, 0);
  MinAccelerationSpline sp;
  Trajectory line;
  ASSERT_TRUE(sp.solve(s, e, Eigen::Matrix3Xd(3, 0), Eigen::VectorXd::Constant(1, 2.0), &line));
  const LimitReport free = evaluateLimits(line, 16, 0.0), dragged = evaluateLimits(line, 16, 0.1);
  EXPECT_NEAR(free.max_thrust_accel, kGravity, 1e-6);
  EXPECT_NEAR(free.max_tilt_deg, 0.0, 1e-6);
  EXPECT_NEAR(dragged.max_thrust_accel, std::hypot(22.5, kGravity), 1e-6);
  EXPECT_NEAR(dragged.max_tilt_deg, std::atan2(22.5, kGravity) * 180.0 / M_PI, 1e-6);
  EXPECT_NEAR(dragged.max_speed, 15.0, 1e-9);
  EXPECT_NEAR(dragged.max_body_rate, 0.0, 1e-9);

  // The allocation with drag keeps the drag-corrected thrust within its limit; the drag-free one does not.
  PlannerParams p = PlannerParams::load(kGeneralist);
  MinAccelerationSpline::State zs, ze;
  Eigen::Matrix3Xd pts;
  zigzag<2>(&zs, &ze, &pts);
  pts.row(1) *= 3.0;  // wider: long, fast pieces
  pts.row(0) *= 3.0;
  ze.col(0).x() *= 3.0;
  p.limits.thrust_accel_max = 25.0;  // a weaker vehicle: at 15 m/s the drag alone needs 24.6
  p.limits.drag_coefficient = 0.0;
  Trajectory blind, aware;
  ASSERT_TRUE(TimeAllocator<2>(p.limits, p.allocation).thesis(zs, ze, pts, &blind).within_limits);
  p.limits.drag_coefficient = 0.1;
  const AllocationResult r = TimeAllocator<2>(p.limits, p.allocation).thesis(zs, ze, pts, &aware);
  ASSERT_TRUE(r.within_limits);
  EXPECT_GT(evaluateLimits(blind, 200, 0.1).max_thrust_accel, p.limits.thrust_accel_max * 1.05);
  const LimitReport rep = evaluateLimits(aware, 200, 0.1);
  EXPECT_LE(rep.max_thrust_accel, p.limits.thrust_accel_max * 1.01);
  EXPECT_LE(rep.max_tilt_deg, p.limits.tilt_max_deg * 1.01);
  EXPECT_GT(aware.duration(), blind.duration());
}

// Gaze: a straight pass along x with a gate off to the side at (40, 20): the heading faces the gate (after
// the rate-limited turn), not the velocity; without a gaze point it is the velocity's; the short horizon
// keeps the long plan's heading.
TEST(Yaw, GazeFacesTheGateAndTheShortHorizonKeepsIt) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  p.yaw.look_ahead = 0.0;
  p.yaw.gaze = YawParams::Gaze::Uncertain;
  MinAccelerationSpline::State s, e;
  s << Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(10, 0, 0);
  e << Eigen::Vector3d(40, 0, 2), Eigen::Vector3d(10, 0, 0);
  MinAccelerationSpline sp;
  Trajectory tr;
  Eigen::Matrix3Xd line(3, 7);  // 8 pieces of 0.5 s, as a race's (the yaw is one cubic per piece)
  for (int i = 0; i < 7; ++i) line.col(i) = Eigen::Vector3d(5.0 * (i + 1), 0, 2);
  ASSERT_TRUE(sp.solve(s, e, line, Eigen::VectorXd::Constant(8, 0.5), &tr));
  const std::vector<Eigen::Vector3d> gaze(8, Eigen::Vector3d(40, 20, 2));
  YawGuide guide;
  guide.gaze = &gaze;
  assignYawFromVelocity(&tr, 0.0, p.yaw, guide);
  for (double t = 1.0; t <= 3.5; t += 0.5) {
    const Eigen::Vector3d c = gaze[0] - tr.position(t);
    EXPECT_NEAR(tr.yaw(t), std::atan2(c.y(), c.x()), 0.03) << t;
  }
  // The turn to it is rate-limited on the samples; the first piece's cubic, fitted to a ramp that stops within
  // it, overshoots that rate by up to 45 %.
  for (double t = 0.0; t <= 1.0; t += 0.01) EXPECT_LE(std::abs(tr.yaw(t, 1)), p.yaw.yaw_rate_max * 1.5) << t;

  ShortHorizonPlanner shp(p);
  VehicleState st = stateAt(tr.position(2.0), 2.0, tr.yaw(2.0));
  st.v = tr.derivative(2.0, 1);
  Trajectory sh;
  ASSERT_TRUE(shp.update(tr, st, &sh));
  for (double t = 2.0; t <= 2.8; t += 0.2) EXPECT_NEAR(sh.yaw(t), tr.yaw(t), 0.03) << t;

  p.yaw.gaze = YawParams::Gaze::None;
  ShortHorizonPlanner velocity(p);
  ASSERT_TRUE(velocity.update(tr, st, &sh));
  EXPECT_LT(std::abs(sh.yaw(2.8)), 0.3 * std::abs(tr.yaw(2.8)));  // turning back to the velocity (0)
  // A gaze list that does not match the pieces is refused, not ignored.
  const std::vector<Eigen::Vector3d> two(2, gaze[0]);
  guide.gaze = &two;
  EXPECT_THROW(assignYawFromVelocity(&tr, 0.0, p.yaw, guide), std::invalid_argument);
}

// A re-plan from a drone faster than the drag lets the thrust limit hold at its start (18.5 m/s: c v^2 alone
// is 34.2 m/s^2) cannot be brought within it by any time scale: the allocation judges the thrust against what
// that start imposes (as it does the speed) instead of stretching every piece to its iteration limit.
TEST(TimeAllocation, ABoundaryBeyondTheDragLimitIsNotStretched) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  MinAccelerationSpline::State s, e;
  s << Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(18.5, 0, 0);
  e << Eigen::Vector3d(80, 10, 3), Eigen::Vector3d(8, 0, 0);
  Eigen::Matrix3Xd pts(3, 2);
  pts << 25, 55, 0, 5, 3, 3;
  Trajectory tr;
  const AllocationResult r = TimeAllocator<2>(p.limits, p.allocation).thesis(s, e, pts, &tr);
  ASSERT_TRUE(r.solved);
  EXPECT_TRUE(r.within_limits);
  EXPECT_LT(tr.duration(), 80.0 / 8.0);  // the stretched plan took > 45 x the straight-line time
  EXPECT_GT(evaluateLimits(tr, 200, p.limits.drag_coefficient).max_thrust_accel, p.limits.thrust_accel_max);
}

// The long plan gazes at a gate not yet seen (uncertain) from the gate before it, and at none once it is seen.
TEST(LongHorizon, GazesAtTheGateNotYetSeen) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  p.yaw.gaze = YawParams::Gaze::Uncertain;
  p.gates.free_crossings = false;  // the same path with the gate seen or not (free crossings move a seen gate's)
  p.allocation.method = TimeAllocationParams::Method::Thesis;  // and the same times (min_time re-times a seen one)
  p.gates.free_end = false;  // the path into the last gates as the cases below were chosen on
  Eigen::Vector3d start;
  auto gates = alphapilotGates(&start);
  auto errorToGate = [&](const std::vector<GateWaypoint>& g, int i) {
    const Trajectory tr = planFromRest(p, start, g);
    const double tm = 0.5 * (crossingTime(tr, g, i - 1) + crossingTime(tr, g, i));  // half-way from gate i-1 to i
    const Eigen::Vector3d c = g[i].center - tr.position(tm);
    return std::abs(wrapAngle(tr.yaw(tm) - std::atan2(c.y(), c.x())));
  };
  // Gates whose approach curves (the velocity's heading half-way there is > 0.1 rad off the gate): with the gate
  // uncertain the heading is within 0.1 rad of it (the rate limit and the cubic fit leave a few degrees).
  for (int i : {1, 2, 5, 9}) {
    auto g = gates;
    const double seen = errorToGate(g, i);
    g[i].uncertainty = 1.5;
    const double unseen = errorToGate(g, i);
    EXPECT_GT(seen, 0.1) << i;
    EXPECT_LT(unseen, 0.1) << i;
    EXPECT_LT(unseen, 0.5 * seen) << i;
  }
}

// The cost's gradient in the waypoints is the jump of p^(2S-1) at each joint (checked against central
// differences of cost(), minimum acceleration and minimum snap).
template <int S>
void checkCostGradient() {
  typename MinDerivativeSpline<S>::State s, e;
  Eigen::Matrix3Xd pts;
  zigzag<S>(&s, &e, &pts);
  const Eigen::VectorXd T = Eigen::VectorXd::LinSpaced(8, 1.0, 2.4);
  MinDerivativeSpline<S> spline;
  Trajectory tr;
  ASSERT_TRUE(spline.solve(s, e, pts, T, &tr));
  const Eigen::Matrix3Xd g = splineCostGradient(tr);
  ASSERT_EQ(g.cols(), pts.cols());
  double scale = 0.0;
  for (int i = 0; i < pts.cols(); ++i)
    for (int d = 0; d < 3; ++d) {
      const double h = 1e-4;
      Eigen::Matrix3Xd q = pts;
      q(d, i) += h;
      spline.solve(s, e, q, T, &tr);
      const double jp = spline.cost();
      q(d, i) -= 2 * h;
      spline.solve(s, e, q, T, &tr);
      const double fd = (jp - spline.cost()) / (2 * h);
      EXPECT_NEAR(g(d, i), fd, 1e-5 * std::max(1.0, std::abs(fd))) << "S " << S << " point " << i << " axis " << d;
      scale = std::max(scale, std::abs(fd));
    }
  EXPECT_GT(scale, 1.0);  // the zigzag's waypoints do pull on the cost
}
TEST(Crossings, CostGradientIsTheJumpOfTheHighestDerivative) {
  checkCostGradient<2>();
  checkCostGradient<4>();
}

// A 90 deg turn through a 2 m gate: its crossing moves toward the inside of the turn, within the box, to the
// box-constrained minimum of the cost (the free coordinate's gradient is zero, the bound one's points outward).
TEST(Crossings, ATurnIsCutInsideTheOpeningToTheConstrainedMinimum) {
  MinAccelerationSpline::State s, e;
  s << Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(8, 0, 0);
  e << Eigen::Vector3d(10, 10, 2), Eigen::Vector3d(0, 8, 0);
  Eigen::Matrix3Xd pts(3, 1);
  pts.col(0) = Eigen::Vector3d(10, 0, 2);  // the corner: a gate facing +x... crossed toward +y
  const Eigen::Vector2d T(1.5, 1.5);
  CrossingGroup grp;
  grp.points = {0};
  grp.axes << Eigen::Vector3d(-1, 1, 0).normalized(), Eigen::Vector3d::UnitZ();  // diagonal gate plane
  grp.hi = Eigen::Vector2d(0.5, 0.5);
  grp.lo = -grp.hi;
  MinAccelerationSpline spline;
  Trajectory tr;
  ASSERT_TRUE(spline.solve(s, e, pts, T, &tr));
  const double j0 = spline.cost();
  Eigen::Matrix3Xd q = pts;
  const Eigen::Matrix2Xd o = optimizeCrossings(&spline, s, e, &q, T, {grp});
  ASSERT_EQ(o.cols(), 1);
  EXPECT_NEAR(o(0, 0), 0.5, 1e-9);   // toward the inside of the turn, up to the bound
  EXPECT_NEAR(o(1, 0), 0.0, 1e-6);   // a level turn: no reason to move up or down
  EXPECT_TRUE(((q - pts).col(0) - grp.axes * o.col(0)).isZero(1e-12));
  ASSERT_TRUE(spline.solve(s, e, q, T, &tr));
  EXPECT_LT(spline.cost(), 0.9 * j0);
  const Eigen::Vector3d g = splineCostGradient(tr).col(0);
  EXPECT_LT(g.dot(grp.axes.col(0)), -1.0);  // still pulled inward: the bound holds it
  EXPECT_NEAR(g.dot(grp.axes.col(1)), 0.0, 1e-6);
  // Without the bound the minimum is farther in, where the gradient vanishes.
  grp.hi = Eigen::Vector2d(50, 50);
  grp.lo = -grp.hi;
  q = pts;
  const Eigen::Matrix2Xd o2 = optimizeCrossings(&spline, s, e, &q, T, {grp}, 200);
  EXPECT_GT(o2(0, 0), 0.5);
  ASSERT_TRUE(spline.solve(s, e, q, T, &tr));
  EXPECT_LT(splineCostGradient(tr).col(0).norm(), 1e-3);
}

// Free crossings on the AlphaPilot course (every gate certain): the plan is shorter, and every gate is crossed
// at least crossing_margin inside its opening; an uncertain gate is crossed at its centre.
TEST(LongHorizon, FreeCrossingsStayInsideTheOpeningAndShortenThePlan) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  Eigen::Vector3d start;
  auto gates = alphapilotGates(&start);
  gates[6].uncertainty = 1.5;  // Gate1 not yet seen
  p.gates.crossing_correction_accel = 0.0;  // the whole 2 sigma, however far (the early box: ANearGateGets...)
  p.gates.free_crossings = false;
  const Trajectory centred = planFromRest(p, start, gates);
  p.gates.free_crossings = true;
  p.gates.crossing_margin = 0.5;
  const Trajectory tr = planFromRest(p, start, gates);
  EXPECT_LT(tr.duration(), centred.duration() - 0.3);
  double t = 0.0, moved = 0.0;
  for (size_t i = 0; i < gates.size(); ++i) {
    const GateCrossing c = findCrossing(tr, gates[i], t + 1e-3, tr.endTime());
    ASSERT_TRUE(c.crossed) << gates[i].name;
    t = c.t;
    EXPECT_GE(c.clearance, p.gates.crossing_margin - 1e-3) << gates[i].name;
    if (i == 6) EXPECT_LT(c.offset.norm(), 1e-3) << "uncertain: at the centre";
    moved = std::max(moved, c.offset.norm());
  }
  EXPECT_GT(moved, 1.0);  // the big diagonal gates (14, 22) let the path cut their corner by more than 1 m
  // A height floor: no crossing below it, nor below the centre of a gate whose centre is below it.
  int lowered = 0;
  for (double floor : {0.0, 2.4}) {
    p.gates.crossing_min_height = floor;
    const Trajectory trf = planFromRest(p, start, gates);
    t = 0.0;
    for (const GateWaypoint& g : gates) {
      const GateCrossing c = findCrossing(trf, g, t + 1e-3, trf.endTime());
      ASSERT_TRUE(c.crossed) << g.name;
      t = c.t;
      const double z = trf.position(c.t).z();
      if (floor > 0.0)
        EXPECT_GE(z, std::min(floor, g.center.z()) - 1e-3) << g.name;
      else
        lowered += z < std::min(2.4, g.center.z()) - 0.05;
    }
  }
  EXPECT_GE(lowered, 1);  // without the floor some crossing is lower: the floor does bind
}

// A gate's crossing box from its first estimate (gates.crossing_correction_accel): the part of 2 sigma that
// cannot be flown out in the time left narrows it. At the same sigma (0.4 m, above limits.unseen_std) the gate
// 0.3 s ahead is crossed at least 0.5 m + (0.8 m less what 6 m/s^2 corrects in 0.3 s) inside its frame, nearer its
// centre than the same gate 3 s ahead, which is no longer crossed at its centre.
TEST(LongHorizon, ANearGateGetsABiggerMarginThanAFarOneAtEqualSigma) {
  PlannerParams p = PlannerParams::load(kGeneralist);
  p.gates.crossing_correction_accel = 6.0;
  p.gates.free_end = false;  // B along its normal: the turn at A that the far crossing cuts
  auto crossingAt = [&](double distance) {
    std::vector<GateWaypoint> gates(2);
    gates[0].name = "A", gates[0].center = Eigen::Vector3d(distance, 0, 3), gates[0].normal = Eigen::Vector3d::UnitX();
    gates[1].name = "B", gates[1].center = Eigen::Vector3d(distance + 3, 20, 3), gates[1].normal = Eigen::Vector3d::UnitY();
    for (GateWaypoint& g : gates) g.half_width = g.half_height = 1.5, g.uncertainty = 0.4;
    LongHorizonPlanner planner(p);
    Trajectory tr;
    EXPECT_TRUE(planner.plan(stateAt(Eigen::Vector3d(0, 0, 3), 0.0, 0.0), gates, &tr));
    return findCrossing(tr, gates[0], tr.t0(), tr.endTime());
  };
  const GateCrossing far = crossingAt(40.0), near = crossingAt(4.0);
  ASSERT_TRUE(far.crossed && near.crossed);
  const double tau = 4.0 / p.allocation.nominal_speed;  // no last plan: the distance at the nominal speed
  EXPECT_GE(near.clearance, p.gates.crossing_margin + 0.8 - 6.0 * tau * tau / 6.0 - 1e-3);
  EXPECT_GE(far.clearance, p.gates.crossing_margin - 1e-3);
  EXPECT_GT(far.offset.norm(), 0.5);                     // turned into the turn, though sigma is 0.4 m
  EXPECT_GT(far.offset.norm(), near.offset.norm() + 0.3);
}

// gates.free_end: the plan ends free at an exit point past the last gate (v_max x min_piece_duration), so the
// finish is crossed at speed along the gate's normal and sooner than with end_speed's fixed end.
TEST(LongHorizon, AFreeEndFliesThroughTheLastGateAtSpeed) {
  Eigen::Vector3d start;
  const auto gates = alphapilotGates(&start);
  double crossing[2], speed[2];
  for (bool free_end : {false, true}) {
    PlannerParams p = PlannerParams::load(kGeneralist);
    p.gates.free_end = free_end;
    LongHorizonPlanner planner(p);
    Trajectory tr;
    ASSERT_TRUE(planner.plan(stateAt(start, 0.0, M_PI / 2), gates, &tr));
    EXPECT_TRUE(planner.lastAllocation().within_limits);
    const GateWaypoint& last = gates.back();
    const Eigen::Vector3d end = tr.position(tr.endTime());
    const double exit = free_end ? p.limits.v_max * p.allocation.min_piece_duration : 0.0;
    EXPECT_LT((end - (last.center + exit * last.normal)).norm(), 1e-6) << "free_end " << free_end;
    const GateCrossing c = findCrossing(tr, last, tr.endTime() - 2.0, tr.endTime());
    ASSERT_TRUE(c.crossed);
    const Eigen::Vector3d v = tr.derivative(c.t, 1);
    EXPECT_GT(v.normalized().dot(last.normal), 0.95) << "free_end " << free_end;
    crossing[free_end] = c.t;
    speed[free_end] = v.norm();
  }
  EXPECT_NEAR(speed[0], PlannerParams::load(kGeneralist).gates.end_speed, 0.1);
  EXPECT_GT(speed[1], 8.0);
  EXPECT_LT(crossing[1], crossing[0] - 0.1);
  std::printf("last gate: fixed end %.2f s at %.1f m/s, free end %.2f s at %.1f m/s\n", crossing[0], speed[0],
              crossing[1], speed[1]);
}
