// Time allocation for the minimum-derivative splines (thesis eqs 5.13-5.15), (1) thesis: T_i = alpha_i d_i / v_m,
// d_i the straight distance of piece i, v_m the nominal speed; alpha_i starts at 1 and is raised (by the violation
// ratio, at least alpha_growth) on every piece whose samples break v_max / a_max, until none does.
// The long horizon's minimum-time allocation is planning/min_time.h; it starts from (1).
#pragma once
#include "planning/planner_params.h"
#include "planning/spline.h"

namespace dr {

// Extremes of a trajectory on samples (every piece: samples_per_piece + 1 points).
struct LimitReport {
  double max_speed = 0.0, max_accel = 0.0;
  double min_thrust_accel = 1e300, max_thrust_accel = 0.0;  // |a + g z|
  double max_body_rate = 0.0;                               // |j_perp| / |a + g z|
  double max_tilt_deg = 0.0;                                // angle of a + g z from world z (checked below 90)
  // Every figure within its limit or not above o's (all: thrust, body rate and tilt too).
  bool notWorseThan(const LimitReport& o, const DynamicLimits& l, bool all, double rel_tol = 1e-6) const;
  bool speedAccelWithin(const DynamicLimits& l, double rel_tol = 1e-6) const;
  bool allWithin(const DynamicLimits& l, double rel_tol = 1e-6) const;
  bool within(const DynamicLimits& l, bool all) const { return all ? allWithin(l) : speedAccelWithin(l); }
};
// drag: the vehicle's c (a_drag = -c |v| v; limits.drag_coefficient, no default: a check without the drag is
// a choice); thrust, tilt and body rate are those of a + c |v| v + g z.
// pieces >= 0: only the first that many pieces.
LimitReport evaluateLimits(const Trajectory& traj, int samples_per_piece, double drag, int pieces = -1);

// The limits between boundary velocities v0 and v1, raised where a boundary is beyond them (no time scale fixes
// it): v_max to their speeds; thrust_accel_max and tilt_max_deg (below 90) to 5 % above the drag's c |v| v + g z
// over margin (a re-plan from a drone above 18 m/s).
DynamicLimits boundaryLimits(const DynamicLimits& l, const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                             double margin = 1.0);

struct AllocationResult {
  bool solved = false;         // a trajectory was written
  bool within_limits = false;  // v_max and a_max hold on samples (all_limits: thrust, tilt, body rate too)
  bool min_time_used = false;  // the long horizon's min_time result kept (false: thesis, or fallback to it)
  int iterations = 0;
  double total_time = 0.0;
  std::string error;           // why a request was refused or cut short ("" if not)
};

template <int S>
class TimeAllocator {
 public:
  using State = typename MinDerivativeSpline<S>::State;
  TimeAllocator(const DynamicLimits& limits, const TimeAllocationParams& params)
      : limits_(limits), params_(params) {}

  // Waypoints: start state, inner points (3 x (N-1)), end state. Writes *out (t0) and, if given, the durations.
  // piece_vmax: a speed limit per piece (N values) on its second half, the approach to its end waypoint.
  // first_duration > 0: the first piece's duration, fixed.
  AllocationResult thesis(const State& start, const State& end, const Eigen::Matrix3Xd& points,
                          Trajectory* out, double t0 = 0.0, Eigen::VectorXd* durations = nullptr,
                          const Eigen::VectorXd* piece_vmax = nullptr, double first_duration = 0.0);

  MinDerivativeSpline<S>& spline() { return spline_; }
  void setDragCoefficient(double c) { limits_.drag_coefficient = c; }

 private:
  DynamicLimits limits_;
  TimeAllocationParams params_;
  MinDerivativeSpline<S> spline_;
};

extern template class TimeAllocator<2>;
extern template class TimeAllocator<4>;

}  // namespace dr
