#include "planning/long_horizon.h"

#include "common/gate_corners.h"

#include <stdexcept>

#include "planning/yaw.h"

namespace dr {

LongHorizonPlanner::LongHorizonPlanner(const Params& params)
    : params_(params), allocator_(params.limits, params.allocation) {}

VehicleState replanStart(const Trajectory& previous, const VehicleState& measured, double max_deviation) {
  if (previous.empty() || max_deviation <= 0.0 || measured.t > previous.endTime()) return measured;
  const FlatReference r = previous.reference(measured.t);
  if (!isValid(r) || (r.p - measured.p).norm() > max_deviation) return measured;
  VehicleState s = measured;
  s.p = r.p;
  s.v = r.v;
  s.a = r.a;
  s.q = Eigen::Quaterniond(Eigen::AngleAxisd(r.yaw, Eigen::Vector3d::UnitZ()));
  return s;
}

// m: a drone past a gate's plane counts as past the gate only within this distance of its centre line.
constexpr double kNearGate = 3.0;

bool LongHorizonPlanner::plan(const VehicleState& state, const std::vector<GateWaypoint>& gates, Trajectory* out) {
  if (!isValid(state) || gates.empty()) return false;
  for (const auto& g : gates)
    if (!isValid(g)) return false;
  std::vector<PathWaypoint> w = gateWaypoints(gates, params_.gates.approach_distance);
  // Drop leading waypoints the drone is on top of, or past (along their gate normal) while near the
  // gate: a drone beside a gate's plane but far from the gate (a course that starts level with a gate,
  // loops) has not passed it.
  const double dmin = params_.gates.min_waypoint_distance;
  size_t first = 0;
  while (first + 1 < w.size()) {
    const Eigen::Vector3d r = state.p - w[first].p;
    const double along = r.dot(w[first].normal);
    const bool near = (r - along * w[first].normal).norm() < kNearGate;
    if ((along > -dmin && near) || r.norm() < dmin)
      ++first;
    else
      break;
  }
  w.erase(w.begin(), w.begin() + first);

  const int M = static_cast<int>(w.size());
  MinAccelerationSpline::State start, end;
  start << state.p, state.v;
  end << w.back().p, params_.gates.end_speed * w.back().normal;
  Eigen::Matrix3Xd points(3, M - 1);
  for (int i = 0; i + 1 < M; ++i) points.col(i) = w[i].p;

  Trajectory tr;
  const AllocationResult res = allocator_.allocate(start, end, points, &tr, state.t);
  if (!res.solved) return false;
  assignYawFromVelocity(&tr, yawOf(state.q), params_.yaw);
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
    if (!isValid(gates_.back())) throw std::invalid_argument("LongHorizonTracker: gate " + names[i] + " is degenerate");
  }
  sequencer_.setGates(gates_);
}

bool LongHorizonTracker::setGateCorners(size_t i, const Corners& corners) {
  if (i >= gates_.size() || !checkGateCorners(corners).empty()) return false;
  const GateWaypoint g = gateFromCorners(gates_[i].name, corners, gates_[i].normal);  // keep the flight direction
  if (!isValid(g)) return false;
  gates_[i] = g;
  sequencer_.setGates(gates_);
  return true;
}

bool LongHorizonTracker::updateState(const VehicleState& s) {
  if (!isValid(s)) return false;
  if (!have_state_) {  // gate normals point along the race, from the first known position
    orientGates(&gates_, s.p);
    sequencer_.setGates(gates_);
  }
  state_ = s;
  have_state_ = true;
  return sequencer_.update(s.p);
}

bool LongHorizonTracker::plan() {
  if (!have_state_ || sequencer_.finished()) return false;
  Trajectory tr;
  const VehicleState start = replanStart(last_, state_, params_.long_horizon.max_deviation);
  if (!planner_.plan(start, sequencer_.remaining(), &tr)) return false;
  last_ = std::move(tr);
  return true;
}

}  // namespace dr
