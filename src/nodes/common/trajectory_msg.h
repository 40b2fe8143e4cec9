// Trajectory <-> drone_racing/PolynomialTrajectory (same coefficient layout:
// piece-major, then x, y, z, yaw, then c_0..c_order; header.stamp = t0).
#pragma once
#include <drone_racing/PolynomialTrajectory.h>
#include <nav_msgs/Path.h>

#include <string>

#include "planning/trajectory.h"

namespace dr {

drone_racing::PolynomialTrajectory toMsg(const Trajectory& t, uint32_t gate_index, const std::string& frame = "world");
// False (out untouched) on sizes that do not match, non-positive durations or
// non-finite values.
bool fromMsg(const drone_racing::PolynomialTrajectory& m, Trajectory* out);

// The trajectory sampled every dt s as a nav_msgs/Path (world frame, yaw as orientation), for rviz.
nav_msgs::Path toPathMsg(const Trajectory& t, double dt, const ros::Time& stamp);  // the first 60 s, every dt

}  // namespace dr
