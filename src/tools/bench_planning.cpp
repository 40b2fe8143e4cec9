// Speed of the planning core (Google Benchmark; no asserts, figures only).
//   Solve: minimum-acceleration (n = 2) and minimum-snap (n = 4) splines in 3-D,
//   N pieces, boundary conditions + waypoints + durations -> Trajectory (memory reused,
//   as in a planner loop); *Fresh builds a new Trajectory object every time.
//   Allocation: the thesis allocation (eqs 5.13-5.15) alone.
//   DefaultProfileAllocation: LongHorizonPlanner::plan from rest through the AlphaPilot final course's nominal
//   gates with every gate known (no v_unseen caps: a race's re-allocation once the gates are seen; args:
//   tighten_passes, gates.free_crossings 0/1, the profile). Needs the AlphaPilot data (skipped with the reason
//   if it is not found).
//   MinTimeAllocation: planning/min_time.h on the same problem (cold / warm start, crossings fixed / free).
//   Counters *_ratio: the worst sampled thrust, tilt, body rate, speed, acceleration over its limit.
#include <benchmark/benchmark.h>

#include <random>

#include "common/config.h"
#include "planning/gates.h"
#include "planning/long_horizon.h"
#include "planning/min_time.h"
#include "planning/planner_params.h"
#include "planning/spline.h"
#include "planning/time_allocation.h"
#include "sim/course.h"

using namespace dr;

namespace {
template <int S>
struct Case {
  typename MinDerivativeSpline<S>::State start, end;
  Eigen::Matrix3Xd points;
  Eigen::VectorXd T;
  explicit Case(int N) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    start.setZero();
    end.setZero();
    end.col(0) = Eigen::Vector3d(3.0 * N, 0, 2);
    points.resize(3, N - 1);
    for (int i = 0; i < N - 1; ++i) points.col(i) = Eigen::Vector3d(3.0 * (i + 1), 2 * u(rng), 2 + u(rng));
    T.resize(N);
    for (int i = 0; i < N; ++i) T[i] = 0.8 + 0.4 * u(rng) * u(rng) + 0.2;
  }
};

template <int S>
void BM_Solve(benchmark::State& st) {
  const int N = st.range(0);
  Case<S> c(N);
  MinDerivativeSpline<S> spline;
  Trajectory tr;
  for (auto _ : st) {
    spline.solve(c.start, c.end, c.points, c.T, &tr);
    benchmark::DoNotOptimize(tr.coefficients().data());
    benchmark::ClobberMemory();
  }
  st.SetComplexityN(N);
}

template <int S>
void BM_SolveFresh(benchmark::State& st) {
  const int N = st.range(0);
  Case<S> c(N);
  MinDerivativeSpline<S> spline;
  for (auto _ : st) {
    Trajectory tr;
    spline.solve(c.start, c.end, c.points, c.T, &tr);
    benchmark::DoNotOptimize(tr.coefficients().data());
  }
  st.SetComplexityN(N);
}

template <int S>
void BM_SolveAndCost(benchmark::State& st) {
  const int N = st.range(0);
  Case<S> c(N);
  MinDerivativeSpline<S> spline;
  Trajectory tr;
  for (auto _ : st) {
    spline.solve(c.start, c.end, c.points, c.T, &tr);
    benchmark::DoNotOptimize(spline.cost());
  }
}

template <int S>
void BM_Allocation(benchmark::State& st) {
  const int N = st.range(0);
  Case<S> c(N);
  DynamicLimits lim{12.0, 15.0, 1.0, 30.0, 6.0};
  TimeAllocationParams ap;
  ap.method = TimeAllocationParams::Method::Thesis;
  ap.nominal_speed = 8.0;
  ap.alpha_growth = 1.1;
  ap.max_iterations = 40;
  ap.min_piece_duration = 0.2;
  ap.samples_per_piece = 16;
  TimeAllocator<S> alloc(lim, ap);
  Trajectory tr;
  AllocationResult r;
  for (auto _ : st) {
    r = alloc.thesis(c.start, c.end, c.points, &tr);
    benchmark::DoNotOptimize(tr.coefficients().data());
  }
  st.counters["total_s"] = r.total_time;
}
// Worst sampled figure over its limit (> 1: beyond it): thrust, tilt, body rate (and speed, acceleration).
void limitCounters(benchmark::State& st, const LimitReport& r, const DynamicLimits& l) {
  st.counters["thrust_ratio"] = r.max_thrust_accel / l.thrust_accel_max;
  st.counters["tilt_ratio"] = r.max_tilt_deg / l.tilt_max_deg;
  st.counters["rate_ratio"] = r.max_body_rate / l.roll_pitch_rate_max;
  st.counters["speed_ratio"] = r.max_speed / l.v_max;
  st.counters["accel_ratio"] = r.max_accel / l.a_max;
}

void BM_DefaultProfileAllocation(benchmark::State& st) {
  PlannerParams pp;
  Course c;
  try {
    pp = PlannerParams::load(repositoryRoot() + "/config/profiles/" +
                             (st.range(2) == 2 ? "generalist.yaml" : "generalist_thesis.yaml"));
    c = Course::loadFile(Course::defaultFile());
  } catch (const std::exception& e) {
    st.SkipWithError(e.what());
    return;
  }
  pp.allocation.tighten_passes = static_cast<int>(st.range(0));
  pp.gates.free_crossings = st.range(1) != 0;
  // The profile: 0 generalist_thesis.yaml (the thesis allocation + tightening passes), 1 the same with method
  // min_time (thesis first, then the minimum-time solve from its durations, effort weight 1e-4), 2 generalist.yaml
  // (the default, as raced).
  if (st.range(2) == 0) pp.allocation.method = TimeAllocationParams::Method::Thesis;
  if (st.range(2) == 1) pp.allocation.method = TimeAllocationParams::Method::MinTime;
  std::vector<GateWaypoint> gates;  // every gate known (uncertainty 0: no v_unseen caps)
  for (const auto& gt : c.nominalRaceGates()) gates.push_back(gateFromCorners(gt.name, gt.corners, Eigen::Vector3d::UnitX()));
  orientGates(&gates, c.initPosition());
  VehicleState rest;
  rest.p = c.initPosition();
  rest.q = c.initOrientation();
  LongHorizonPlanner planner(pp);
  Trajectory tr;
  bool ok = true;
  for (auto _ : st) {
    ok = planner.plan(rest, gates, &tr) && ok;  // not from a previous plan: allocated anew every time
    benchmark::DoNotOptimize(tr.coefficients().data());
  }
  if (!ok) st.SkipWithError("the long horizon refused the plan");
  st.counters["pieces"] = static_cast<double>(tr.pieces());
  st.counters["total_s"] = planner.lastAllocation().total_time;
  st.counters["within_limits"] = planner.lastAllocation().within_limits;
  st.counters["min_time_used"] = planner.lastAllocation().min_time_used;
  st.counters["min_time_iterations"] = planner.lastAllocation().min_time_used ? planner.lastAllocation().iterations : 0;
  limitCounters(st, evaluateLimits(tr, pp.allocation.samples_per_piece, pp.limits.drag_coefficient), pp.limits);
}

// The long horizon's problem of BM_DefaultProfileAllocation, built as LongHorizonPlanner::plan builds it from rest with
// every gate known: gateWaypoints() with the profile's exit / entry points, the leading waypoints the drone is on or
// past dropped, the end along the last normal at end_speed (or free: gates.free_end), and each certain gate's crossing
// box (crossing_margin from the edges, not below crossing_min_height) as one group of its inner waypoints.
struct RaceProblem {
  PlannerParams pp;
  MinAccelerationSpline::State start, end;
  Eigen::Matrix3Xd points;
  std::vector<CrossingGroup> groups;
  std::string error;
};
RaceProblem alphaPilotProblem() {
  RaceProblem rp;
  Course c;
  try {
    rp.pp = PlannerParams::load(repositoryRoot() + "/config/profiles/generalist.yaml");
    c = Course::loadFile(Course::defaultFile());
  } catch (const std::exception& e) {
    rp.error = e.what();
    return rp;
  }
  const GateParams& gp = rp.pp.gates;
  std::vector<GateWaypoint> gates;
  for (const auto& gt : c.nominalRaceGates()) gates.push_back(gateFromCorners(gt.name, gt.corners, Eigen::Vector3d::UnitX()));
  orientGates(&gates, c.initPosition());
  std::vector<PathWaypoint> w =
      gateWaypoints(gates, gp.approach_distance, gp.exit_distance, gp.exit_turn_deg, gp.entry_distance,
                    lastExitDistance(rp.pp));
  const Eigen::Vector3d p0 = c.initPosition();
  size_t first = 0;
  while (first + 1 < w.size()) {  // long_horizon.cpp's drop rule (kNearGate 3 m), without a previous plan
    const Eigen::Vector3d r = p0 - w[first].p;
    const double along = r.dot(w[first].normal);
    const bool near = (r - along * w[first].normal).norm() < 3.0;
    if ((along > -gp.min_waypoint_distance && near) || r.norm() < gp.min_waypoint_distance) ++first;
    else break;
  }
  w.erase(w.begin(), w.begin() + first);
  const int M = static_cast<int>(w.size());
  rp.start << p0, Eigen::Vector3d::Zero();
  rp.end << w.back().p, gp.end_speed * w.back().normal;
  if (gp.free_end) rp.end = MinAccelerationSpline::freeEndAt(w.back().p);
  rp.points.resize(3, M - 1);
  std::vector<int> group_of(gates.size(), -1);
  for (int i = 0; i + 1 < M; ++i) {
    rp.points.col(i) = w[i].p;
    if (!gp.free_crossings || (gp.free_end && w[i].gate == w.back().gate)) continue;
    const GateWaypoint& g = gates[w[i].gate];
    const Eigen::Vector2d b =
        Eigen::Vector2d(g.half_width - gp.crossing_margin, g.half_height - gp.crossing_margin).cwiseMax(0.0);
    if (b.isZero()) continue;
    int& k = group_of[w[i].gate];
    if (k < 0) {
      CrossingGroup cg;
      cg.axes << gateWidthAxis(g), gateHeightAxis(g);
      cg.hi = b;
      cg.lo = -b;
      const double hz = cg.axes(2, 1);
      if (hz > 0.1) cg.lo.y() = std::min(0.0, std::max(-b.y(), (gp.crossing_min_height - g.center.z()) / hz));
      k = static_cast<int>(rp.groups.size());
      rp.groups.push_back(cg);
    }
    rp.groups[k].points.push_back(i);
  }
  return rp;
}

// MinTimeAllocator (planning/min_time.h) on that problem. args: warm 0/1, free crossings 0/1.
//   cold: from no durations (init_speed_ratio); warm: a re-plan from the cold solution with the drone 0.05 s
//   along it (its state there as the start, the first piece 0.05 s shorter, the solution's offsets).
void BM_MinTimeAllocation(benchmark::State& st) {
  RaceProblem rp = alphaPilotProblem();
  if (!rp.error.empty()) {
    st.SkipWithError(rp.error.c_str());
    return;
  }
  const bool warm = st.range(0) != 0;
  if (st.range(1) == 0) rp.groups.clear();
  MinTimeParams mp;
  mp.samples_per_piece = rp.pp.allocation.samples_per_piece;
  mp.max_seconds = 0.5;
  MinTimeAllocator alloc(rp.pp.limits, mp);
  Trajectory tr;
  MinTimeResult r = alloc.solve(rp.start, rp.end, rp.points, rp.groups, Eigen::VectorXd(), &tr);
  if (!r.solved) {
    st.SkipWithError(r.error.c_str());
    return;
  }
  MinAccelerationSpline::State start = rp.start;
  Eigen::VectorXd init;
  Eigen::Matrix2Xd offsets = r.offsets;
  if (warm) {
    const double dt = 0.05;
    start << tr.position(dt), tr.derivative(dt, 1);
    init = r.durations;
    init[0] -= dt;
  }
  for (auto _ : st) {
    r = alloc.solve(start, rp.end, rp.points, rp.groups, init, &tr, 0.0, warm ? &offsets : nullptr);
    benchmark::DoNotOptimize(tr.coefficients().data());
  }
  st.counters["pieces"] = static_cast<double>(tr.pieces());
  st.counters["total_s"] = r.total_time;
  st.counters["within_limits"] = r.within_limits;
  st.counters["iterations"] = r.iterations;
  st.counters["evaluations"] = r.evaluations;
  limitCounters(st, evaluateLimits(tr, rp.pp.allocation.samples_per_piece, rp.pp.limits.drag_coefficient), rp.pp.limits);
}
}  // namespace

#define PIECES Arg(2)->Arg(5)->Arg(10)->Arg(20)->Arg(50)->Arg(100)->Arg(200)
BENCHMARK_TEMPLATE(BM_Solve, 2)->PIECES->Complexity(benchmark::oN);
BENCHMARK_TEMPLATE(BM_Solve, 4)->PIECES->Complexity(benchmark::oN);
BENCHMARK_TEMPLATE(BM_SolveFresh, 2)->PIECES->Complexity(benchmark::oN);
BENCHMARK_TEMPLATE(BM_SolveFresh, 4)->PIECES->Complexity(benchmark::oN);
BENCHMARK_TEMPLATE(BM_SolveAndCost, 4)->Arg(10)->Arg(200);

BENCHMARK_TEMPLATE(BM_Allocation, 2)->Arg(12)->Arg(33)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Allocation, 4)->Arg(10)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DefaultProfileAllocation)
    ->Args({0, 0, 0})->Args({4, 0, 0})->Args({0, 1, 0})->Args({4, 1, 0})->Args({4, 1, 1})->Args({4, 1, 2})->Args({0, 1, 2})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MinTimeAllocation)->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1})->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
