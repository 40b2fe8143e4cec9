// Long-horizon planner (thesis ch. 5): a minimum-acceleration spline from the
// current state through every remaining gate in race order.
#pragma once
#include <vector>

#include "common/types.h"
#include "planning/gates.h"
#include "planning/planner_params.h"
#include "planning/time_allocation.h"
#include "planning/trajectory.h"

namespace dr {

// Where a re-solve starts. Re-solving from the measured state at 60 Hz feeds every tracking
// error back into the plan (the reference follows the drone and the controller never corrects
// it: in the simulator the drone sank 2 m in 3 s). So a re-solve starts from the previous
// trajectory's p, v and yaw at state.t while the drone is within max_deviation of it, and from
// the measured state otherwise (first plan, large disturbance). max_deviation 0: always measured.
VehicleState replanStart(const Trajectory& previous, const VehicleState& measured, double max_deviation);

class LongHorizonPlanner {
 public:
  using Params = PlannerParams;
  explicit LongHorizonPlanner(const Params& params);

  // Start: state p and v (a minimum-acceleration spline fixes derivatives 0..1 at
  // its ends, so the state's acceleration is not imposed). Waypoints: gateWaypoints()
  // of remaining_gates, without the leading ones the drone is already past or within
  // min_waypoint_distance of. End: the last waypoint, velocity end_speed along the
  // last gate's normal. Time: by params.allocation. Yaw: along the velocity from the
  // state's yaw. t0 = state.t. Returns false (out untouched) on invalid input
  // (non-finite state or gates, no gate) or a failed solve.
  bool plan(const VehicleState& state, const std::vector<GateWaypoint>& remaining_gates, Trajectory* out);

  const std::vector<PathWaypoint>& waypoints() const { return waypoints_; }  // of the last plan
  const AllocationResult& lastAllocation() const { return result_; }
  const Params& params() const { return params_; }

 private:
  Params params_;
  TimeAllocator<2> allocator_;
  std::vector<PathWaypoint> waypoints_;
  AllocationResult result_;
};

}  // namespace dr
