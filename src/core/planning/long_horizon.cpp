#include "planning/long_horizon.h"

#include "common/gate_corners.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "planning/crossings.h"
#include "planning/yaw.h"

namespace dr {

namespace {
MinTimeParams minTimeParams(const TimeAllocationParams& a) {
  MinTimeParams p;
  p.effort_weight = a.min_time_effort_weight;
  p.penalty_weight = a.min_time_penalty_weight;
  p.margin = a.min_time_margin;
  p.rate_margin = a.min_time_rate_margin;
  p.thrust_margin = a.min_time_thrust_margin;
  p.samples_per_piece = a.samples_per_piece;
  p.check_samples = a.samples_per_piece;
  p.min_duration = std::min(0.5 * a.min_piece_duration, 0.05);
  p.max_iterations = a.min_time_iterations;
  return p;
}
}  // namespace

LongHorizonPlanner::LongHorizonPlanner(const Params& params)
    : params_(params), allocator_(params.limits, params.allocation),
      min_time_(params.limits, minTimeParams(params.allocation)) {}

VehicleState replanStart(const Trajectory& previous, const VehicleState& measured, double max_deviation,
                         bool* from_previous) {
  if (from_previous) *from_previous = false;
  if (previous.empty() || max_deviation <= 0.0 || measured.t > previous.endTime()) return measured;
  const FlatReference r = previous.reference(measured.t);
  if (!isValid(r) || (r.p - measured.p).norm() > max_deviation) return measured;
  if (from_previous) *from_previous = true;
  VehicleState s = measured;
  s.p = r.p;
  s.v = r.v;
  s.a = r.a;
  s.q = Eigen::Quaterniond(Eigen::AngleAxisd(r.yaw, Eigen::Vector3d::UnitZ()));
  return s;
}

// m: a drone past a gate's plane counts as past the gate only within this distance of its centre line.
constexpr double kNearGate = 3.0;
// m: a waypoint that moved more than this since the last plan (a new gate estimate) re-times its pieces.
constexpr double kMovedWaypoint = 0.3;

bool LongHorizonPlanner::uncertain(const GateWaypoint& g) const {
  return params_.limits.v_unseen > 0.0 && g.uncertainty > params_.limits.unseen_std;
}

bool LongHorizonPlanner::crossingBox(const GateWaypoint& g, CrossingGroup* c) const {
  const double m = params_.gates.crossing_margin + params_.gates.crossing_std_factor * g.uncertainty;
  const Eigen::Vector2d b = Eigen::Vector2d(g.half_width - m, g.half_height - m).cwiseMax(0.0);
  if (!params_.gates.free_crossings || g.uncertainty > params_.limits.unseen_std || b.isZero()) return false;
  c->axes << gateWidthAxis(g), gateHeightAxis(g);
  c->hi = b;
  c->lo = -b;
  // Not below crossing_min_height (nor above the centre on that account): the width axis is level, so the
  // height offset alone moves the crossing up or down.
  const double hz = c->axes(2, 1);
  if (hz > 0.1) c->lo.y() = std::min(0.0, std::max(-b.y(), (params_.gates.crossing_min_height - g.center.z()) / hz));
  return true;
}

bool LongHorizonPlanner::plan(const VehicleState& state, const std::vector<GateWaypoint>& gates, Trajectory* out,
                              int first_slot, bool from_previous) {
  if (!isValid(state) || gates.empty()) return false;
  for (const auto& g : gates)
    if (!isValid(g)) return false;
  std::vector<PathWaypoint> w = gateWaypoints(gates, params_.gates.approach_distance, params_.gates.exit_distance,
                                              params_.gates.exit_turn_deg, params_.gates.entry_distance);
  std::vector<long> keys(w.size());
  for (size_t i = 0; i < w.size(); ++i)
    keys[i] = 3L * (first_slot + w[i].gate) + (i > 0 && w[i - 1].gate == w[i].gate ? keys[i - 1] % 3 + 1 : 0);
  // The last plan's arrival time at a waypoint key (NaN: not in it, or timing not kept).
  const bool timed = params_.long_horizon.keep_timing && from_previous;
  auto arrival = [&](long key) {
    if (timed)
      for (size_t k = 0; k < keys_.size(); ++k)
        if (keys_[k] == key) return arrival_[k];
    return std::numeric_limits<double>::quiet_NaN();
  };
  // Drop leading waypoints the last plan had dropped or reaches within kMinLead; without its timing, those the
  // drone is on top of, or past (along their gate normal) while near the gate: a drone beside a
  // gate's plane but far from the gate (a course that starts level with a gate, loops) has not passed it.
  const double dmin = params_.gates.min_waypoint_distance;
  size_t first = 0;
  while (first + 1 < w.size()) {
    const double ta = arrival(keys[first]);
    const Eigen::Vector3d r = state.p - w[first].p;
    const double along = r.dot(w[first].normal);
    const bool near = (r - along * w[first].normal).norm() < kNearGate;
    const bool dropped_before = timed && !keys_.empty() && keys[first] < keys_.front();
    if (dropped_before || (std::isfinite(ta) ? ta < state.t + kMinLead : ((along > -dmin && near) || r.norm() < dmin)))
      ++first;
    else
      break;
  }
  w.erase(w.begin(), w.begin() + first);
  keys.erase(keys.begin(), keys.begin() + first);

  const int M = static_cast<int>(w.size());
  MinAccelerationSpline::State start, end;
  start << state.p, state.v;
  end << w.back().p, params_.gates.end_speed * w.back().normal;
  Eigen::Matrix3Xd points(3, M - 1);
  for (int i = 0; i + 1 < M; ++i) points.col(i) = w[i].p;
  // The last plan's crossing offset of a waypoint (world, m; zero if it had none).
  auto lastOffset = [&](long key) {
    for (size_t k = 0; k < keys_.size(); ++k)
      if (keys_[k] == key) return Eigen::Vector3d(offsets_[k]);
    return Eigen::Vector3d(Eigen::Vector3d::Zero());
  };

  // Durations: the last plan's, if it reaches every waypoint left, in order and ahead of now, and none
  // of them moved more than kMovedWaypoint (a new gate estimate) or became certain or uncertain.
  // Otherwise allocated anew, but the piece the drone is on keeps its duration if its end waypoint
  // did not change: the allocation's growth cannot lower what a fixed start velocity asks of it, and
  // a far gate's new estimate must not re-time it.
  // The offset each waypoint carries from the last plan. The gate the drone flies to keeps its crossing where
  // it is in the gate's plane while that point is still inside the new opening (a late view that moves the
  // gate a little asks nothing of a drone about to cross it); then it has not moved. Along the normal the
  // point follows the new plane: kept off it, a path crossing a yawed gate obliquely passes elsewhere (slalom).
  std::vector<Eigen::Vector3d> carry(M);
  std::vector<bool> stays(M, false);
  for (int i = 0; i + 1 < M; ++i) {
    carry[i] = lastOffset(keys[i]);
    CrossingGroup box;
    if (!timed || w[i].gate != w[0].gate || !crossingBox(gates[w[i].gate], &box)) continue;
    for (size_t k = 0; k < keys_.size(); ++k)
      if (keys_[k] == keys[i]) {
        const Eigen::Vector3d r = waypoints_[k].p - w[i].p;
        const Eigen::Vector2d uv = box.axes.transpose() * r;
        if (std::abs(r.dot(w[i].normal)) <= kMovedWaypoint && (uv.array() >= box.lo.array() - 1e-9).all() &&
            (uv.array() <= box.hi.array() + 1e-9).all()) {
          carry[i] = r - r.dot(w[i].normal) * w[i].normal;  // onto the new plane: an oblique path crosses elsewhere
          stays[i] = true;
        }
      }
  }
  // kept: the last plan's durations; times_kept: each is there and positive; keep: and no waypoint moved
  // (beyond kMovedWaypoint) or changed certainty; first_kept: keep holds for the first piece.
  Eigen::VectorXd kept(M);
  bool keep = timed, first_kept = timed, times_kept = timed;
  for (int i = 0; i < M && times_kept; ++i) {
    const double ta = arrival(keys[i]);
    kept[i] = ta - (i == 0 ? state.t : arrival(keys[i - 1]));
    times_kept = std::isfinite(ta) && kept[i] >= 0.5 * kMinLead;
    keep = keep && times_kept;
    for (size_t k = 0; k < keys_.size() && keep; ++k)
      if (keys_[k] == keys[i])
        keep = (stays[i] || (waypoints_[k].p - offsets_[k] - w[i].p).norm() <= kMovedWaypoint) &&
               uncertain_[k] == uncertain(gates[w[i].gate]);
    if (i == 0) first_kept = keep;
  }
  // long_horizon.settle_time: while the drone is less than settle_time from the waypoint it flies to and that
  // waypoint stays, the piece it is on keeps its few hundredths of a second; re-timing the pieces after it (a
  // gate ahead moved or turned certain) can bend that short rest far beyond the body-rate limit, which the
  // drone cannot follow. Such a re-allocation (first piece above settle_body_rate x body_rate_max) is put
  // off: the plan keeps the last times through the new points, and the allocation is tried again at every
  // re-plan until it bends the first piece less or the drone is past that waypoint.
  const bool settling = params_.long_horizon.settle_time > 0.0 && timed && first_kept && times_kept &&
                        kept[0] < params_.long_horizon.settle_time;
  if (realloc_pending_) keep = false;
  realloc_pending_ = false;

  const Eigen::Matrix3Xd base = points;
  auto solveKept = [&](Trajectory* tr, AllocationResult* res) {
    points = base;
    for (int i = 0; i + 1 < M; ++i) points.col(i) += carry[i];
    res->solved = allocator_.spline().solve(start, end, points, kept, tr, state.t);
    if (!res->solved) return false;
    const LimitReport rep = evaluateLimits(*tr, params_.allocation.samples_per_piece, params_.limits.drag_coefficient);
    res->within_limits =
        params_.allocation.all_limits ? rep.allWithin(params_.limits) : rep.speedAccelWithin(params_.limits);
    res->total_time = tr->duration();
    return true;
  };
  Trajectory tr;
  AllocationResult res;
  if (keep) {
    if (!solveKept(&tr, &res)) return false;
  } else {
    // Pieces into an uncertain gate approach it at most at v_unseen (and slowly enough for the camera to see it).
    Eigen::VectorXd vcap = Eigen::VectorXd::Constant(M, 1e300);
    bool capped = false;
    for (int i = 0; i < M; ++i)
      if (uncertain(gates[w[i].gate])) {
        vcap[i] = params_.limits.unseenSpeed();
        capped = true;
      }
    // The gate the drone flies to keeps its crossing while the piece to it keeps its time; the others are
    // free in their openings (gates.free_crossings): offsets that minimise the cost at the allocated times,
    // then allocated again through them.
    const int frozen = first_kept ? w[0].gate : -1;
    std::vector<CrossingGroup> groups;
    std::vector<int> group_of(gates.size(), -1);
    for (int i = 0; i + 1 < M; ++i) {
      const GateWaypoint& g = gates[w[i].gate];
      if (w[i].gate == frozen) {
        points.col(i) += carry[i];
        continue;
      }
      CrossingGroup c;
      if (!crossingBox(g, &c)) continue;
      int& k = group_of[w[i].gate];
      if (k < 0) {
        k = static_cast<int>(groups.size());
        groups.push_back(c);
      }
      groups[k].points.push_back(i);
    }
    const Eigen::VectorXd* cap = capped ? &vcap : nullptr;
    res = allocator_.thesis(start, end, points, &tr, state.t, nullptr, cap, first_kept ? kept[0] : 0.0);
    if (!res.solved) return false;
    bool min_time_used = false;
    if (params_.allocation.method == TimeAllocationParams::Method::MinTime) {
      // Minimum time from the thesis allocation's durations, the certain gates' crossings free in their boxes.
      // Kept if it is faster and every limit the thesis plan met holds on samples (else the thesis plan below).
      double floor = std::min(params_.allocation.min_time_floor, std::min(state.p.z(), end(2, 0)) - 0.1);
      for (int i = 0; i + 1 < M; ++i) floor = std::min(floor, points(2, i) - 0.1);
      min_time_.setFloor(floor);
      Trajectory trm;
      Eigen::VectorXd T0 = Eigen::Map<const Eigen::VectorXd>(tr.durations().data(), M);
      std::vector<bool> hold(M, false);
      if (params_.allocation.min_time_hold_uncertain)
        for (int i = 0; i < M; ++i) hold[i] = uncertain(gates[w[i].gate]);
      // min_time_warm_start: from the last plan (its durations for every piece not held, its crossings),
      // when it reaches every waypoint left; else from the thesis durations and the openings' centres.
      Eigen::Matrix2Xd off0 = Eigen::Matrix2Xd::Zero(2, static_cast<int>(groups.size()));
      const bool warm = params_.allocation.min_time_warm_start && times_kept;
      if (warm) {
        for (int i = 0; i < M; ++i)
          if (!hold[i]) T0[i] = kept[i];
        for (size_t g = 0; g < groups.size(); ++g) {
          Eigen::Vector2d o = Eigen::Vector2d::Zero();
          for (int i : groups[g].points) o += groups[g].axes.transpose() * carry[i];
          off0.col(g) = (o / groups[g].points.size()).cwiseMax(groups[g].lo).cwiseMin(groups[g].hi);
        }
      }
      const MinTimeResult r = min_time_.solve(start, end, points, groups, T0, &trm, state.t, warm ? &off0 : nullptr,
                                              cap, first_kept ? kept[0] : 0.0, &hold);
      const LimitReport thesis_rep =
          evaluateLimits(tr, params_.allocation.samples_per_piece, params_.limits.drag_coefficient);
      if (r.solved && trm.duration() < tr.duration() &&
          r.report.notWorseThan(thesis_rep, params_.limits, params_.allocation.all_limits)) {
        points = r.points;
        tr = std::move(trm);
        res.within_limits = params_.allocation.all_limits ? r.report.allWithin(params_.limits)
                                                          : r.report.speedAccelWithin(params_.limits);
        res.min_time_used = true;
        res.iterations = r.iterations;
        res.total_time = tr.duration();
        min_time_used = true;
      }
    }
    if (!groups.empty() && !min_time_used) {
      const Eigen::Matrix3Xd centred = points;
      optimizeCrossings(&allocator_.spline(), start, end, &points,
                        Eigen::Map<const Eigen::VectorXd>(tr.durations().data(), M), groups);
      Trajectory tr2;
      const AllocationResult res2 =
          allocator_.thesis(start, end, points, &tr2, state.t, nullptr, cap, first_kept ? kept[0] : 0.0);
      // Kept if it is within the limits the centred plan met, and not slower (or the first within them). A
      // second round (offsets at the new times) was measured: no faster, and one official draw lost.
      if (res2.solved && (res2.within_limits || !res.within_limits) &&
          (tr2.duration() <= tr.duration() || (res2.within_limits && !res.within_limits))) {
        res = res2;
        tr = std::move(tr2);
      } else {
        points = centred;
      }
    }
  }
  if (!keep && settling &&
      evaluateLimits(tr, params_.allocation.samples_per_piece, params_.limits.drag_coefficient, 1).max_body_rate >
          params_.long_horizon.settle_body_rate * params_.limits.body_rate_max) {
    Trajectory kept_tr;
    AllocationResult kept_res;
    if (solveKept(&kept_tr, &kept_res)) {
      tr = std::move(kept_tr);
      res = kept_res;
      keep = true;
      realloc_pending_ = true;
    }
  }
  // Gaze: each piece faces the next gate centre at or after its end waypoint (an exit point's piece: the next
  // gate), if that gate is to be gazed at.
  std::vector<Eigen::Vector3d> gaze(M, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  if (params_.yaw.gaze != YawParams::Gaze::None)
    for (int i = 0; i < M; ++i)
      for (int j = i; j < M; ++j)
        if (w[j].center) {
          // uncertain() is the v_unseen rule's test (off with v_unseen 0); the gaze reads unseen_std alone.
          if (params_.yaw.gaze == YawParams::Gaze::All || gates[w[j].gate].uncertainty > params_.limits.unseen_std)
            gaze[i] = gates[w[j].gate].center;
          break;
        }
  YawGuide guide;
  if (params_.yaw.gaze != YawParams::Gaze::None) guide.gaze = &gaze;
  assignYawFromVelocity(&tr, yawOf(state.q), params_.yaw, guide);
  arrival_.resize(M);
  double t = state.t;
  for (int i = 0; i < M; ++i) arrival_[i] = t += tr.durations()[i];
  offsets_.assign(M, Eigen::Vector3d::Zero());
  for (int i = 0; i + 1 < M; ++i) {
    offsets_[i] = points.col(i) - w[i].p;
    w[i].p = points.col(i);
  }
  keys_ = std::move(keys);
  uncertain_.resize(M);
  for (int i = 0; i < M; ++i) uncertain_[i] = uncertain(gates[w[i].gate]);
  kept_timing_ = keep;
  *out = std::move(tr);
  waypoints_ = std::move(w);
  result_ = res;
  return true;
}

}  // namespace dr

namespace dr {

LongHorizonTracker::LongHorizonTracker(const PlannerParams& params, const std::vector<std::string>& names,
                                       const std::vector<Corners>& nominal)
    : params_(params), planner_(params), sequencer_(params.gates.sequencer_margin) {
  if (names.size() != nominal.size() || names.empty())
    throw std::invalid_argument("LongHorizonTracker: " + std::to_string(names.size()) + " gate names for " +
                                std::to_string(nominal.size()) + " corner sets");
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string why = checkGateCorners(nominal[i]);
    if (!why.empty()) throw std::invalid_argument("LongHorizonTracker: gate " + names[i] + ": " + why);
    gates_.push_back(gateFromCorners(names[i], nominal[i], Eigen::Vector3d::UnitX()));
    gates_.back().uncertainty = 1e9;  // the nominal prior until perception says otherwise
    if (!isValid(gates_.back())) throw std::invalid_argument("LongHorizonTracker: gate " + names[i] + " is degenerate");
  }
  sequencer_.setGates(gates_);
}

bool LongHorizonTracker::setGateCorners(size_t i, const Corners& corners, double uncertainty) {
  if (i >= gates_.size() || !checkGateCorners(corners).empty() || !(uncertainty >= 0.0)) return false;
  GateWaypoint g = gateFromCorners(gates_[i].name, corners, gates_[i].normal);  // keep the flight direction
  if (!isValid(g)) return false;
  g.uncertainty = uncertainty;
  g.entry = gates_[i].entry;  // from the nominal course, once
  gates_[i] = g;
  sequencer_.setGates(gates_);
  return true;
}

bool LongHorizonTracker::updateState(const VehicleState& s) {
  if (!isValid(s)) return false;
  if (!have_state_) {  // gate normals point along the race, from the first known position
    orientGates(&gates_, s.p);
    markEntries(&gates_, s.p, params_.gates.entry_turn_deg);
    sequencer_.setGates(gates_);
  }
  state_ = s;
  have_state_ = true;
  return sequencer_.update(s.p);
}

bool LongHorizonTracker::plan() {
  if (!have_state_ || sequencer_.finished()) return false;
  Trajectory tr;
  bool from_previous = false;
  const VehicleState start = replanStart(last_, state_, params_.long_horizon.max_deviation, &from_previous);
  if (!planner_.plan(start, sequencer_.remaining(), &tr, sequencer_.nextIndex(), from_previous)) return false;
  last_ = std::move(tr);
  return true;
}

}  // namespace dr
