// Yaw along the velocity (thesis eq. 6.2): psi = atan2(v_y, v_x), unwrapped,
// rate-limited, held when the horizontal speed is ~0.
#pragma once
#include "planning/planner_params.h"
#include "planning/trajectory.h"

namespace dr {

// Fills the yaw polynomial of every piece of *traj: the heading is sampled every sample_dt from yaw0 at the start,
// each step moving towards atan2(v_y, v_x) (unwrapped) by at most yaw_rate_max * dt, kept when the horizontal speed
// is below min_speed. Each piece gets the polynomial (degree min(order, 5)) matching the sampled yaw at both ends
// (from degree 4 its rate too: C1) and the inner samples in least squares. guide (optional) changes the target:
// - gaze: one point per piece (NaN: none; another count throws std::invalid_argument): while the sample is more
//   than yaw.gaze_min_distance (horizontal) from it and moving, face that point (the gate the piece flies to);
// - follow: face follow's yaw at follow_t + (sample time - traj's start) (the short horizon: the long plan's).
struct YawGuide {
  const std::vector<Eigen::Vector3d>* gaze = nullptr;
  const Trajectory* follow = nullptr;
  double follow_t = 0.0;
};
void assignYawFromVelocity(Trajectory* traj, double yaw0, const YawParams& params, const YawGuide& guide = {});

}  // namespace dr
