// Crossing points free inside the gate openings: a gate's waypoints move together in its plane by o (along the
// width, height axes) within a box lo <= o <= hi. At fixed durations the spline's cost is quadratic in its
// waypoints: the offsets solve a small box-constrained QP (gradient: the jump of p^(2S-1) at each joint; Hessian:
// one spline solve per offset coordinate) by projected coordinate descent, exact per coordinate.
#pragma once
#include "planning/spline.h"

namespace dr {

// d cost / d q_i for each inner waypoint q_i of a minimum-derivative spline (degree 2S-1, as solved by
// MinDerivativeSpline<S>): 2 (p^(2S-1)(t_i+) - p^(2S-1)(t_i-)). The free joint derivatives are optimal, so
// their own change does not enter (envelope theorem). 3 x (pieces - 1).
Eigen::Matrix3Xd splineCostGradient(const Trajectory& tr);

struct CrossingGroup {
  std::vector<int> points;                       // inner waypoint indices that move together
  Eigen::Matrix<double, 3, 2> axes;              // unit in-plane directions (width, height)
  Eigen::Vector2d lo = Eigen::Vector2d::Zero();  // offset bounds, m: lo <= 0 <= hi
  Eigen::Vector2d hi = Eigen::Vector2d::Zero();
};

// Moves *points by the offsets that minimise the spline's cost at durations T within each group's box, and
// returns them (2 x groups; zero where a solve fails: *points is then unchanged).
Eigen::Matrix2Xd optimizeCrossings(MinAccelerationSpline* spline, const MinAccelerationSpline::State& start,
                                   const MinAccelerationSpline::State& end, Eigen::Matrix3Xd* points,
                                   const Eigen::VectorXd& T, const std::vector<CrossingGroup>& groups, int sweeps = 50);

}  // namespace dr
