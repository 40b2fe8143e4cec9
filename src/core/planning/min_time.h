// Minimum-time allocation for the long horizon's minimum-acceleration spline (S = 2, cubic pieces, C2), with
// analytic gradients (MINCO / GCOPTER style, written for this spline's velocity form):
//   minimise J(T, y) = sum_i T_i + w_e E(T, q) + w_p P(T, q),   q = waypoints, moved by the crossing offsets y
//   E = int |a|^2 dt (the spline's cost, eq. 5.12), P = sum over K + 1 samples per piece of (T_i / K) h(z),
//   h(z) = max(0, z)^3 (C2), z the relative violation of: |v| <= v_max, |a| <= a_max, |f| <= thrust_accel_max,
//   |f| >= thrust_accel_min, tilt of f <= tilt_max (tilt_gate near a waypoint), |j_f,perp| / |f| <=
//   roll_pitch_rate_max, z >= floor_z
//   (f = a + c|v|v + g z, the thrust's share with the drag of LimitReport; j_f its rate), each at margin * limit.
// Variables: T_i = min_duration + exp(tau_i) (always above min_duration), and per crossing group (a gate's free
// waypoints, planning/crossings.h) y_k = mid_k + half_k sin(s_k) inside its box [lo, hi] (smooth, bounded).
//
// The spline: with the velocities v_j at the joints as unknowns a cubic piece is its Hermite form, and the
// optimality of E in the inner velocities is the tridiagonal SPD system A(T) v = b(T, q) (the C2 condition),
// solved by one forward / backward sweep, O(N). Gradient: E is stationary in v, so dE/dtheta is its partial
// at fixed v (envelope); P's dependence through v is one adjoint solve A mu = dP/dv (A symmetric, the same
// factorisation), dP/dtheta = dP/dtheta|_v - mu^T dR/dtheta|_v with R = A v - b = dE/dv. Sample times
// t = (k / K) T_i enter through dP/dt. So a value and its full gradient cost two tridiagonal sweeps plus the
// samples: O(N K).
#pragma once
#include "planning/crossings.h"
#include "planning/time_allocation.h"

namespace dr {

// One evaluation's parts (of the last value()).
struct MinTimeTerms {
  double time = 0.0, effort = 0.0;                    // sum T, E
  double penalty[7] = {0, 0, 0, 0, 0, 0, 0};          // per Term bit, in bit order (unweighted)
};

struct MinTimeResult {
  bool solved = false;         // a trajectory was written
  bool within_limits = false;  // report.allWithin(limits) (the raw limits, not the boundary-relaxed ones)
  int iterations = 0, evaluations = 0;
  double total_time = 0.0;
  Eigen::VectorXd durations;   // N
  Eigen::Matrix3Xd points;     // 3 x (N-1), the crossings moved
  Eigen::Matrix2Xd offsets;    // 2 x groups: per group, the offset along its axes
  LimitReport report;          // evaluateLimits(out, check_samples, drag)
  std::string error;           // why a request was refused ("" if not)
};

class MinTimeAllocator {
 public:
  using State = MinAccelerationSpline::State;  // columns p, v
  MinTimeAllocator(const DynamicLimits& limits, const MinTimeParams& params) : limits_(limits), params_(params) {}

  // Start / end state, the inner waypoints (3 x (N-1); the free ones at their box's zero offset), the crossing
  // groups (may be empty), the initial durations (N values: a warm start; empty: cold start, see init_speed_ratio,
  // with groups the durations optimised alone first) and optionally the initial offsets (2 x groups). Writes the
  // trajectory (t0, yaw coefficients zero) into *out unless refused (out untouched then).
  // piece_vmax (N values, > 0): a speed limit on the second half of each piece (as TimeAllocator::thesis);
  // first_duration > 0: the first piece keeps that duration (its gradient held at zero); hold (N flags): pieces
  // that keep their initial duration the same way.
  MinTimeResult solve(const State& start, const State& end, const Eigen::Matrix3Xd& points,
                      const std::vector<CrossingGroup>& groups, const Eigen::VectorXd& initial_durations,
                      Trajectory* out, double t0 = 0.0, const Eigen::Matrix2Xd* initial_offsets = nullptr,
                      const Eigen::VectorXd* piece_vmax = nullptr, double first_duration = 0.0,
                      const std::vector<bool>* hold = nullptr);

  // Problem set-up without solving (for tests and for solve()): "" or why it is refused.
  std::string setProblem(const State& start, const State& end, const Eigen::Matrix3Xd& points,
                         const std::vector<CrossingGroup>& groups);
  // J at durations T and inner waypoints P (raw variables), with dJ/dT and dJ/dP (every inner waypoint's
  // coordinates, free or not) if asked. NaN where the durations are not positive.
  double value(const Eigen::VectorXd& T, const Eigen::Matrix3Xd& P, Eigen::VectorXd* gT = nullptr,
               Eigen::Matrix3Xd* gP = nullptr);
  // The optimiser's variables x = [tau (N) ; s (2 per group)] and J(x) with dJ/dx.
  int numVariables() const { return n_ + 2 * static_cast<int>(groups_.size()); }
  Eigen::VectorXd encode(const Eigen::VectorXd& T, const Eigen::Matrix2Xd& offsets) const;
  void decode(const Eigen::VectorXd& x, Eigen::VectorXd* T, Eigen::Matrix3Xd* P, Eigen::Matrix2Xd* offsets) const;
  double valueOf(const Eigen::VectorXd& x, Eigen::VectorXd* grad);
  const MinTimeTerms& lastTerms() const { return terms_; }

  void setFloor(double z) { params_.floor_z = z; }
  void setDragCoefficient(double c) { limits_.drag_coefficient = c; }

 private:
  DynamicLimits limits_;
  MinTimeParams params_;
  // Problem.
  int n_ = 0;
  bool free_end_ = false;  // the end velocity is an unknown (MinAccelerationSpline::freeEnd)
  int lastUnknown() const { return free_end_ ? n_ : n_ - 1; }
  Eigen::Matrix<double, 3, 2> start_, end_;
  Eigen::Matrix3Xd centres_;
  std::vector<CrossingGroup> groups_;
  Eigen::VectorXd tail_vl_;   // per piece: the second half's speed threshold (margin * min(v_max, piece_vmax))
  std::vector<bool> held_;    // per piece: duration held (gradient zero)
  double vl_ = 0, al_ = 0, fmax_ = 0, fmin_ = 0, cos_tilt_ = -2, wl_ = 0;  // penalty thresholds
  double cos_tilt_gate_ = -2, tilt_gate_distance_ = 0;  // the tilt's threshold near a waypoint, and how near
  // Work buffers (no allocation once sized).
  Eigen::Matrix3Xd pos_, vel_, mu_, gpos_, gvel_;
  Eigen::VectorXd piv_, low_;  // tridiagonal LDL^T of A(T): pivots, sub-diagonal multipliers
  std::vector<Eigen::Matrix<double, 4, 3>, Eigen::aligned_allocator<Eigen::Matrix<double, 4, 3>>> coef_, gcoef_;
  Eigen::VectorXd gT_;
  MinTimeTerms terms_;
  MinAccelerationSpline spline_;
  void factor(const Eigen::VectorXd& T);        // A(T) over the inner joints 1..N-1
  void solveFactored(const Eigen::VectorXd& T, Eigen::Matrix3Xd* rhs) const;  // in place, columns 1..N-1
};

}  // namespace dr
