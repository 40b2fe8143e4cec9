#include "planning/long_horizon.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "common/gate_corners.h"
#include "planning/yaw.h"

namespace dr {

namespace {
MinTimeParams minTimeParams(const TimeAllocationParams& a) {
  MinTimeParams p = a.min_time;
  p.samples_per_piece = p.check_samples = a.samples_per_piece;
  p.min_duration = std::min(0.5 * a.min_piece_duration, 0.05);
  return p;
}
}  // namespace

LongHorizonPlanner::LongHorizonPlanner(const PlannerParams& params)
    : params_(params), allocator_(params.limits, params.allocation),
      min_time_(params.limits, minTimeParams(params.allocation)) {}

void LongHorizonPlanner::setDragCoefficient(double c) {
  if (c == params_.limits.drag_coefficient) return;
  params_.limits.drag_coefficient = c;
  allocator_.setDragCoefficient(c);
  min_time_.setDragCoefficient(c);
  realloc_pending_ = true;
}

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
// The cosine of the steepest angle to a gate's normal at which a crossing is judged by where the path pierces it.
constexpr double kMinCrossingCos = 0.1;

// The speed cap on the approach to g from p: limits.unseenSpeed at that distance for an uncertain gate.
double LongHorizonPlanner::approachCap(const GateWaypoint& g, const Eigen::Vector3d& p) const {
  return uncertain(g) ? params_.limits.unseenSpeed((g.center - p).norm()) : std::numeric_limits<double>::infinity();
}

bool LongHorizonPlanner::uncertain(const GateWaypoint& g) const {
  return params_.limits.v_unseen > 0.0 && g.uncertainty > params_.limits.unseen_std;
}

// The opening less, from each edge, crossing_margin and crossing_std_factor sigma; for a gate not yet localised
// (uncertainty above unseen_std) less what a late correction d can fly out in the time tau left to it (a cubic asks
// about 6 d / tau^2, at most crossing_correction_accel; tau: the last plan's arrival, else at nominal_speed).
// An oblique pass (crossing_depth > 0): the margin m holds for passes up to crossing_oblique_deg from the normal
// (theta, in the plane of the normal and one opening axis); beyond it, it grows as the margin across the path and
// the frame's depth crossed obliquely do, by f(theta) - f(theta_0), f = m / cos(theta) + crossing_depth tan(theta)
// (theta: the last plan's velocity there, else the chord through the waypoints either side).
bool LongHorizonPlanner::crossingBox(const Draft& d, int i, CrossingGroup* c) const {
  const GateParams& p = params_.gates;
  const GateWaypoint& g = (*d.gates)[d.w[i].gate];
  c->axes << gateWidthAxis(g), gateHeightAxis(g);
  const int k = last_.find(d.keys[i]);
  const double tau = k >= 0 ? std::max(0.0, last_.arrival[k] - d.state.t)
                            : (g.center - d.state.p).norm() / params_.allocation.nominal_speed;
  const double credit =
      g.uncertainty > params_.limits.unseen_std ? p.crossing_correction_accel * tau * tau / 6.0 : 0.0;
  const double m = p.crossing_margin + std::max(0.0, p.crossing_std_factor * g.uncertainty - credit);
  Eigen::Vector2d margin(m, m);
  if (p.crossing_depth > 0.0) {
    Eigen::Vector3d dir = k >= 0 ? last_.velocity[k] : Eigen::Vector3d::Zero();
    if (!(dir.norm() > 1e-3)) dir = d.w[i + 1].p - (i > 0 ? d.w[i - 1].p : d.state.p);
    const double tan0 = std::tan(p.crossing_oblique_deg * M_PI / 180.0);
    const auto across = [&](double tan) { return m * std::sqrt(1.0 + tan * tan) + p.crossing_depth * tan; };
    for (int a = 0; a < 2; ++a) {
      const double along = std::abs(dir.dot(g.normal)), side = std::abs(dir.dot(c->axes.col(a)));
      if (side > tan0 * along) margin[a] += across(side / std::max(along, 1e-6 * side)) - across(tan0);
    }
  }
  const Eigen::Vector2d b = (Eigen::Vector2d(g.half_width, g.half_height) - margin).cwiseMax(0.0);
  if (!p.free_crossings || b.isZero()) return false;
  c->hi = b;
  c->lo = -b;
  // Not below crossing_min_height (the width axis is level: the height offset alone moves the crossing in z).
  const double hz = c->axes(2, 1);
  if (hz > 0.1) c->lo.y() = std::min(0.0, std::max(-b.y(), (p.crossing_min_height - g.center.z()) / hz));
  return true;
}

int LongHorizonPlanner::LastPlan::find(long key) const {
  const auto k = std::find(keys.begin(), keys.end(), key);
  return k == keys.end() ? -1 : static_cast<int>(k - keys.begin());
}

double LongHorizonPlanner::arrival(const Draft& d, long key) const {
  const int k = d.timed ? last_.find(key) : -1;
  return k < 0 ? std::numeric_limits<double>::quiet_NaN() : last_.arrival[k];
}

// The waypoints of the gates left, keyed by race slot (slot * 3 + rank within the gate), without the leading
// ones the drone is done with: those the last plan had dropped or reaches within kMinLead; without its timing,
// those the drone is on top of, or past (along their gate normal) while within kNearGate of the gate.
LongHorizonPlanner::Draft LongHorizonPlanner::draft(const VehicleState& state, const std::vector<GateWaypoint>& gates,
                                                    int first_slot, bool from_previous) const {
  Draft d;
  d.state = state;
  d.gates = &gates;
  d.timed = params_.long_horizon.keep_timing && from_previous;
  d.w = gateWaypoints(gates, params_.gates.approach_distance, params_.gates.exit_distance, params_.gates.exit_turn_deg,
                      params_.gates.entry_distance, lastExitDistance(params_));
  d.keys.resize(d.w.size());
  for (size_t i = 0; i < d.w.size(); ++i)
    d.keys[i] = 3L * (first_slot + d.w[i].gate) + (i > 0 && d.w[i - 1].gate == d.w[i].gate ? d.keys[i - 1] % 3 + 1 : 0);
  const double dmin = params_.gates.min_waypoint_distance;
  size_t first = 0;
  for (; first + 1 < d.w.size(); ++first) {
    const double ta = arrival(d, d.keys[first]);
    const Eigen::Vector3d r = state.p - d.w[first].p;
    const double along = r.dot(d.w[first].normal);
    const bool near = (r - along * d.w[first].normal).norm() < kNearGate;
    const bool dropped_before = d.timed && !last_.keys.empty() && d.keys[first] < last_.keys.front();
    const bool done = std::isfinite(ta) ? ta < state.t + kMinLead : ((along > -dmin && near) || r.norm() < dmin);
    if (!dropped_before && !done) break;
  }
  d.w.erase(d.w.begin(), d.w.begin() + first);
  d.keys.erase(d.keys.begin(), d.keys.begin() + first);
  const int M = d.pieces();
  d.start << state.p, state.v;
  d.end << d.w.back().p, params_.gates.end_speed * d.w.back().normal;
  if (params_.gates.free_end) d.end = MinAccelerationSpline::freeEndAt(d.w.back().p);
  d.base.resize(3, M - 1);
  for (int i = 0; i + 1 < M; ++i) d.base.col(i) = d.w[i].p;
  d.points = d.base;
  return d;
}

// The offset each waypoint carries from the last plan, in its gate's plane. The gate the drone flies to keeps its
// crossing where it is while that point is inside the new opening and within kMovedWaypoint of its new plane (it
// then stays: has not moved). Along the normal too, while the path through it still pierces the new plane inside
// the opening: a point moved d metres s seconds before the drone reaches it asks for 2 d / s^2 (5 cm at 0.03 s:
// 110 m/s^2).
void LongHorizonPlanner::carryCrossings(Draft* d) const {
  const int M = d->pieces();
  d->carry.assign(M, Eigen::Vector3d::Zero());
  d->stays.assign(M, false);
  for (int i = 0; i + 1 < M; ++i) {
    const Eigen::Vector3d& n = d->w[i].normal;
    const int k = last_.find(d->keys[i]);
    if (k >= 0) d->carry[i] = last_.offsets[k] - last_.offsets[k].dot(n) * n;  // in the plane
    CrossingGroup box;
    if (k < 0 || !d->timed || d->w[i].gate != d->w[0].gate || !crossingBox(*d, i, &box)) continue;
    const Eigen::Vector3d r = last_.waypoints[k].p - d->w[i].p;
    auto inside = [&box](const Eigen::Vector3d& x) {
      const Eigen::Vector2d uv = box.axes.transpose() * x;
      return (uv.array() >= box.lo.array() - 1e-9).all() && (uv.array() <= box.hi.array() + 1e-9).all();
    };
    const Eigen::Vector3d& v = last_.velocity[k];
    const Eigen::Vector3d u = v.norm() > 1e-6 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::Zero();
    const double rn = r.dot(n), un = u.dot(n);
    if (std::abs(rn) > kMovedWaypoint || !inside(r)) continue;
    d->stays[i] = true;
    // Along the normal too where the last plan's path through the old point still pierces the new plane inside the
    // opening (an oblique path pierces it |rn| tan(angle) to the side); else in the plane only.
    d->carry[i] = std::abs(un) > kMinCrossingCos && inside(r - rn / un * u) ? r : Eigen::Vector3d(r - rn * n);
  }
}

// The last plan's durations (kept), whether each is there and positive (times_kept), whether they hold for the
// re-plan (keep: and no waypoint moved beyond kMovedWaypoint or changed its approach cap) and for its first piece
// (first_kept: a re-allocation then keeps the first piece's duration).
void LongHorizonPlanner::keepTimes(Draft* d) const {
  const int M = d->pieces();
  d->kept.resize(M);
  d->keep = d->first_kept = d->times_kept = d->timed;
  for (int i = 0; i < M && d->times_kept; ++i) {
    const double ta = arrival(*d, d->keys[i]);
    d->kept[i] = ta - (i == 0 ? d->state.t : arrival(*d, d->keys[i - 1]));
    d->times_kept = std::isfinite(ta) && d->kept[i] >= 0.5 * kMinLead;
    d->keep = d->keep && d->times_kept;
    const int k = last_.find(d->keys[i]);
    if (d->keep && k >= 0)
      d->keep = (d->stays[i] || (last_.waypoints[k].p - last_.offsets[k] - d->w[i].p).norm() <= kMovedWaypoint) &&
                last_.cap[k] == approachCap((*d->gates)[d->w[i].gate], d->state.p);
    if (i == 0) d->first_kept = d->keep;
  }
}

// The last plan's durations through the new points, each carrying its crossing.
bool LongHorizonPlanner::solveKept(Draft* d, Trajectory* tr, AllocationResult* res) {
  d->points = d->base;
  for (int i = 0; i + 1 < d->pieces(); ++i) d->points.col(i) += d->carry[i];
  res->solved = allocator_.spline().solve(d->start, d->end, d->points, d->kept, tr, d->state.t);
  if (!res->solved) return false;
  res->within_limits = evaluateLimits(*tr, params_.allocation.samples_per_piece, params_.limits.drag_coefficient)
                           .within(params_.limits, params_.allocation.all_limits);
  res->total_time = tr->duration();
  return true;
}

// The gates whose crossings are free in their openings (gates.free_crossings), a group of waypoints each. The
// gate the drone flies to keeps its crossing (carried) while the piece to it keeps its time.
std::vector<CrossingGroup> LongHorizonPlanner::crossingGroups(Draft* d) const {
  const int frozen = d->first_kept ? d->w[0].gate : -1;
  std::vector<CrossingGroup> groups;
  std::vector<int> group_of(d->gates->size(), -1);
  for (int i = 0; i + 1 < d->pieces(); ++i) {
    if (d->w[i].gate == frozen) {
      d->points.col(i) += d->carry[i];
      continue;
    }
    CrossingGroup c;
    // A free end (gates.free_end) is the last gate's exit point: that gate is crossed at its centre, along its normal.
    if ((params_.gates.free_end && d->w[i].gate == d->w.back().gate) || !crossingBox(*d, i, &c)) continue;
    int& k = group_of[d->w[i].gate];
    if (k < 0) {
      k = static_cast<int>(groups.size());
      groups.push_back(c);
    }
    groups[k].points.push_back(i);
  }
  return groups;
}

// Durations and crossings anew: the thesis allocation (pieces into an uncertain gate at most at v_unseen), then
// min_time from its durations with the certain gates' crossings free, kept if faster and no limit the thesis plan
// met is broken; else the crossings that minimise the thesis plan's cost, allocated again through them.
bool LongHorizonPlanner::allocate(Draft* d, Trajectory* tr, AllocationResult* res) {
  const int M = d->pieces();
  Eigen::VectorXd vcap(M);  // 1e300: none (a certain gate)
  for (int i = 0; i < M; ++i) vcap[i] = std::min(approachCap((*d->gates)[d->w[i].gate], d->state.p), 1e300);
  const std::vector<CrossingGroup> groups = crossingGroups(d);
  const Eigen::VectorXd* cap = (vcap.array() < 1e300).any() ? &vcap : nullptr;
  const double first = d->first_kept ? d->kept[0] : 0.0;
  *res = allocator_.thesis(d->start, d->end, d->points, tr, d->state.t, nullptr, cap, first);
  if (!res->solved) return false;
  if (params_.allocation.method == TimeAllocationParams::Method::MinTime && minTime(d, groups, cap, tr, res)) return true;
  if (groups.empty()) return true;
  const Eigen::Matrix3Xd centred = d->points;
  optimizeCrossings(&allocator_.spline(), d->start, d->end, &d->points,
                    Eigen::Map<const Eigen::VectorXd>(tr->durations().data(), M), groups);
  Trajectory tr2;
  const AllocationResult res2 = allocator_.thesis(d->start, d->end, d->points, &tr2, d->state.t, nullptr, cap, first);
  // Kept if it is within the limits the centred plan met, and not slower (or the first within them).
  if (res2.solved && (res2.within_limits || !res->within_limits) &&
      (tr2.duration() <= tr->duration() || (res2.within_limits && !res->within_limits))) {
    *res = res2;
    *tr = std::move(tr2);
  } else {
    d->points = centred;
  }
  return true;
}

// min_time from the thesis plan *tr (planning/min_time.h); replaces it when faster and not worse on any limit.
// Warm start (min_time_warm_start): from the last plan's durations (for every piece not held) and crossings when
// it reaches every waypoint left; else from the thesis durations and the openings' centres.
bool LongHorizonPlanner::minTime(Draft* d, const std::vector<CrossingGroup>& groups, const Eigen::VectorXd* cap,
                                 Trajectory* tr, AllocationResult* res) {
  const int M = d->pieces();
  double floor = std::min(params_.allocation.min_time_floor, std::min(d->state.p.z(), d->end(2, 0)) - 0.1);
  for (int i = 0; i + 1 < M; ++i) floor = std::min(floor, d->points(2, i) - 0.1);
  min_time_.setFloor(floor);
  Eigen::VectorXd T0 = Eigen::Map<const Eigen::VectorXd>(tr->durations().data(), M);
  std::vector<bool> hold(M, false);
  if (params_.allocation.min_time_hold_uncertain)
    for (int i = 0; i < M; ++i) hold[i] = uncertain((*d->gates)[d->w[i].gate]);
  Eigen::Matrix2Xd off0 = Eigen::Matrix2Xd::Zero(2, static_cast<int>(groups.size()));
  const bool warm = params_.allocation.min_time_warm_start && d->times_kept;
  if (warm) {
    for (int i = 0; i < M; ++i)
      if (!hold[i]) T0[i] = d->kept[i];
    for (size_t g = 0; g < groups.size(); ++g) {
      Eigen::Vector2d o = Eigen::Vector2d::Zero();
      for (int i : groups[g].points) o += groups[g].axes.transpose() * d->carry[i];
      off0.col(g) = (o / groups[g].points.size()).cwiseMax(groups[g].lo).cwiseMin(groups[g].hi);
    }
  }
  Trajectory trm;
  const MinTimeResult r = min_time_.solve(d->start, d->end, d->points, groups, T0, &trm, d->state.t,
                                          warm ? &off0 : nullptr, cap, d->first_kept ? d->kept[0] : 0.0, &hold);
  const LimitReport thesis = evaluateLimits(*tr, params_.allocation.samples_per_piece, params_.limits.drag_coefficient);
  if (!r.solved || !(trm.duration() < tr->duration()) ||
      !r.report.notWorseThan(thesis, params_.limits, params_.allocation.all_limits))
    return false;
  d->points = r.points;
  *tr = std::move(trm);
  res->within_limits = r.report.within(params_.limits, params_.allocation.all_limits);
  res->min_time_used = true;
  res->iterations = r.iterations;
  res->total_time = tr->duration();
  return true;
}

// long_horizon.settle_time: while the drone is less than settle_time from the waypoint it flies to, a re-allocation
// that bends the piece it is on beyond settle_body_rate x roll_pitch_rate_max is put off: the plan keeps the last
// times through the new points, and the allocation is tried again at every re-plan.
void LongHorizonPlanner::settle(Draft* d, bool settling, Trajectory* tr, AllocationResult* res) {
  if (d->keep || !settling ||
      !(evaluateLimits(*tr, params_.allocation.samples_per_piece, params_.limits.drag_coefficient, 1).max_body_rate >
        params_.long_horizon.settle_body_rate * params_.limits.roll_pitch_rate_max))
    return;
  Trajectory kept_tr;
  AllocationResult kept_res;
  if (!solveKept(d, &kept_tr, &kept_res)) return;
  *tr = std::move(kept_tr);
  *res = kept_res;
  d->keep = true;
  realloc_pending_ = true;
}

// Yaw along the velocity; with yaw.gaze each piece faces the next gate centre at or after its end waypoint (an
// exit point's piece: the next gate), if that gate is to be gazed at (every gate, or one not yet certain).
void LongHorizonPlanner::assignYaw(const Draft& d, Trajectory* tr) const {
  const int M = d.pieces();
  std::vector<Eigen::Vector3d> gaze(M, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  if (params_.yaw.gaze != YawParams::Gaze::None)
    for (int i = 0; i < M; ++i)
      for (int j = i; j < M; ++j)
        if (d.w[j].center) {
          const GateWaypoint& g = (*d.gates)[d.w[j].gate];
          if (params_.yaw.gaze == YawParams::Gaze::All || g.uncertainty > params_.limits.unseen_std) gaze[i] = g.center;
          break;
        }
  YawGuide guide;
  if (params_.yaw.gaze != YawParams::Gaze::None) guide.gaze = &gaze;
  assignYawFromVelocity(tr, yawOf(d.state.q), params_.yaw, guide);
}

// What the next re-plan reads of this one: each waypoint as crossed, its key, arrival time, crossing offset and
// its gate's approach cap.
void LongHorizonPlanner::remember(Draft* d, const Trajectory& tr, const AllocationResult& res) {
  const int M = d->pieces();
  last_.arrival.resize(M);
  last_.cap.resize(M);
  last_.velocity.resize(M);
  double t = d->state.t;
  for (int i = 0; i < M; ++i) {
    last_.arrival[i] = t += tr.durations()[i];
    last_.cap[i] = approachCap((*d->gates)[d->w[i].gate], d->state.p);
    last_.velocity[i] = tr.derivative(std::min(t, tr.endTime()), 1);
  }
  last_.offsets.assign(M, Eigen::Vector3d::Zero());
  for (int i = 0; i + 1 < M; ++i) {
    last_.offsets[i] = d->points.col(i) - d->w[i].p;
    d->w[i].p = d->points.col(i);
  }
  last_.keys = std::move(d->keys);
  last_.waypoints = std::move(d->w);
  kept_timing_ = d->keep;
  result_ = res;
}

bool LongHorizonPlanner::plan(const VehicleState& state, const std::vector<GateWaypoint>& gates, Trajectory* out,
                              int first_slot, bool from_previous) {
  if (!isValid(state) || gates.empty()) return false;
  for (const auto& g : gates)
    if (!isValid(g)) return false;
  Draft d = draft(state, gates, first_slot, from_previous);
  carryCrossings(&d);
  keepTimes(&d);
  const bool settling = params_.long_horizon.settle_time > 0.0 && d.timed && d.first_kept && d.times_kept &&
                        d.kept[0] < params_.long_horizon.settle_time;
  if (std::exchange(realloc_pending_, false)) d.keep = false;
  Trajectory tr;
  AllocationResult res;
  if (!(d.keep ? solveKept(&d, &tr, &res) : allocate(&d, &tr, &res))) return false;
  settle(&d, settling, &tr, &res);
  assignYaw(d, &tr);
  remember(&d, tr, res);
  *out = std::move(tr);
  return true;
}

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

bool LongHorizonTracker::setGateCorners(int slot, const Corners& corners, double uncertainty) {
  const size_t i = static_cast<size_t>(slot);
  if (slot < 0 || i >= gates_.size() || !checkGateCorners(corners).empty() || !(uncertainty >= 0.0)) return false;
  GateWaypoint g = gateFromCorners(gates_[i].name, corners, gates_[i].normal);  // keep the flight direction
  if (!isValid(g)) return false;
  g.uncertainty = uncertainty;
  g.entry = gates_[i].entry;  // from the nominal course, once
  gates_[i] = g;
  sequencer_.setGates(gates_);
  return true;
}

bool LongHorizonTracker::setDragCoefficient(double c) {
  if (!(c >= 0.0) || !std::isfinite(c)) return false;
  params_.limits.drag_coefficient = c;
  planner_.setDragCoefficient(c);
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
  if (!have_state_) return false;
  if (sequencer_.finished()) return !stopped_ && (stopped_ = stop());
  bool from_previous = false;
  const VehicleState start = replanStart(last_, state_, params_.long_horizon.max_deviation, &from_previous);
  return planner_.plan(start, sequencer_.remaining(), &last_, sequencer_.nextIndex(), from_previous);  // or untouched
}

// Whether p is clear of every gate's frame by c: outside its slab |(p - centre).n| < c, or outside its opening
// grown by c, or (on the way, not to hover) inside its opening less the collision radius.
bool LongHorizonTracker::clear(const Eigen::Vector3d& p, double c, bool hover) const {
  const double r0 = params_.gates.collision_radius;
  for (const GateWaypoint& g : gates_) {
    const Eigen::Vector3d r = p - g.center;
    const double w = std::abs(r.dot(gateWidthAxis(g))), h = std::abs(r.dot(gateHeightAxis(g)));
    if (std::abs(r.dot(g.normal)) < c && w < g.half_width + c && h < g.half_height + c &&
        (hover || w > g.half_width - r0 || h > g.half_height - r0))
      return false;
  }
  return true;
}

// After the last gate (long_horizon.stop_accel > 0): a cubic from the state along the velocity to a hover point,
// at a constant deceleration where no height is to be gained, the hover held kMaxPieceDuration at the start's yaw.
// The hover point is not below gates.crossing_min_height; the deceleration is the first of 1, 1.5, 2 x stop_accel
// whose path (every 0.05 s) and hover point are clear of every gate's frame by stop_clearance, else the hardest.
bool LongHorizonTracker::stop() {
  const LongHorizonParams& lh = params_.long_horizon;
  if (!(lh.stop_accel > 0.0)) return false;
  const VehicleState s = replanStart(last_, state_, lh.max_deviation);
  const double yaw = yawOf(s.q);
  for (double k : {1.0, 1.5, 2.0}) {
    const double T = std::max(0.2, s.v.norm() / (k * lh.stop_accel));
    Eigen::Vector3d h = s.p + 0.5 * T * s.v;
    h.z() = std::max(h.z(), params_.gates.crossing_min_height);
    const Eigen::Vector3d dp = h - s.p, c2 = 3.0 * dp / (T * T) - 2.0 * s.v / T, c3 = -2.0 * dp / (T * T * T) + s.v / (T * T);
    std::vector<double> c(2 * 4 * 4, 0.0);
    for (int a = 0; a < 3; ++a) {
      c[4 * a] = s.p[a], c[4 * a + 1] = s.v[a], c[4 * a + 2] = c2[a], c[4 * a + 3] = c3[a];
      c[16 + 4 * a] = h[a];
    }
    c[12] = c[28] = yaw;
    Trajectory tr(s.t, 3, {T, Trajectory::kMaxPieceDuration}, c);
    bool ok = clear(h, lh.stop_clearance, true);
    for (double t = 0.0; t < T && ok; t += 0.05) ok = clear(tr.position(s.t + t), lh.stop_clearance, false);
    if (ok || k == 2.0) {
      last_ = std::move(tr);
      return true;
    }
  }
  return false;
}

std::vector<Eigen::Vector3d> LongHorizonTracker::waypoints() const {
  std::vector<Eigen::Vector3d> out;
  for (const PathWaypoint& w : planner_.waypoints()) out.push_back(w.p);
  return out;
}

}  // namespace dr
