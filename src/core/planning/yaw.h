// Yaw along the velocity (thesis eq. 6.2): psi = atan2(v_y, v_x), unwrapped,
// rate-limited, held when the horizontal speed is ~0.
#pragma once
#include "planning/planner_params.h"
#include "planning/trajectory.h"

namespace dr {

// Fills the yaw polynomial of every piece of *traj: the heading is sampled every
// sample_dt from yaw0 at the start, each step moving towards atan2(v_y, v_x)
// (unwrapped: the nearest equivalent angle) by at most yaw_rate_max * dt, and kept
// when the horizontal speed is below min_speed. Each piece then gets the
// polynomial (degree min(order, 5)) matching the sampled yaw and its rate at both
// ends (C1 yaw) and the inner samples in least squares.
void assignYawFromVelocity(Trajectory* traj, double yaw0, const YawParams& params);

}  // namespace dr
