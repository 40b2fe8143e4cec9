// Short-horizon planner (thesis 6.3): a minimum-snap spline from the drone's current state over the next t_h
// seconds of the long-horizon trajectory.
#pragma once
#include "planning/planner_params.h"
#include "planning/spline.h"

namespace dr {

// A short horizon: the long trajectory and the drone's state in, the trajectory the reference is sampled from
// out (the interface the short-horizon stage and its plugins share).
class ShortHorizon {
 public:
  virtual ~ShortHorizon() = default;
  // *out must start at state.t. false: keep the last short trajectory (out untouched).
  virtual bool update(const Trajectory& long_traj, const VehicleState& state, Trajectory* out) = 0;
};

class ShortHorizonPlanner : public ShortHorizon {
 public:
  explicit ShortHorizonPlanner(const PlannerParams& params) : params_(params) {}

  // 1. t_c: the time on long_traj closest to state.p, searched within +-search_window of the last t_c (6.3.2); on
  //    a new long trajectory (its id() changed) the search restarts around clamp(state.t) on it.
  // 2. Waypoints long(t_c + k t_d), k = 1 .. M-1 (M = round(t_h / t_d), t_h clipped to the end of long_traj), M
  //    pieces of equal duration; with merge_time > 0 each is moved by the start's position and velocity offset
  //    from long(t_c), fading to zero over merge_time (cubic Hermite).
  // 3. Minimum snap from the drone's p, v, a (jerk: the last output's, else the long trajectory's) to the long
  //    trajectory's p, v, a, j at t_c + t_h.
  // 4. Yaw along the velocity (with yaw.gaze: the long trajectory's yaw), from the last output's yaw (else the
  //    state's), rate-limited.
  // *out starts at state.t. Returns false (out untouched) on invalid input.
  bool update(const Trajectory& long_traj, const VehicleState& state, Trajectory* out) override;

  double progressTime() const { return t_c_; }  // t_c on the long trajectory (absolute)
  void reset();

 private:
  double closestTime(const Trajectory& tr, const Eigen::Vector3d& p, double lo, double hi) const;
  PlannerParams params_;
  MinSnapSpline spline_;
  bool have_tc_ = false;
  uint64_t long_id_ = 0;
  double t_c_ = 0.0;
  Trajectory last_;
};

}  // namespace dr
