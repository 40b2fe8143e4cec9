#include "common/trajectory_msg.h"

#include <cmath>

#include <stdexcept>

namespace dr {

drone_racing::PolynomialTrajectory toMsg(const Trajectory& t, uint32_t gate_index, const std::string& frame) {
  drone_racing::PolynomialTrajectory m;
  m.header.stamp = ros::Time(std::max(0.0, t.t0()));
  m.header.frame_id = frame;
  m.order = t.order();
  m.durations = t.durations();
  m.coefficients = t.coefficients();
  m.gate_index = gate_index;
  return m;
}

bool fromMsg(const drone_racing::PolynomialTrajectory& m, Trajectory* out) {
  try {
    *out = Trajectory(m.header.stamp.toSec(), static_cast<int>(m.order), m.durations, m.coefficients);
    return !out->empty();
  } catch (const std::invalid_argument&) {
    return false;
  }
}

nav_msgs::Path toPathMsg(const Trajectory& t, double dt, const ros::Time& stamp) {
  nav_msgs::Path path;
  path.header.stamp = stamp;
  path.header.frame_id = "world";
  for (const FlatReference& r : t.sample(dt, 60.0)) {  // a minute ahead: the hover held after the finish is 1e4 s
    geometry_msgs::PoseStamped ps;
    ps.header = path.header;
    ps.pose.position.x = r.p.x();
    ps.pose.position.y = r.p.y();
    ps.pose.position.z = r.p.z();
    ps.pose.orientation.z = std::sin(0.5 * r.yaw);
    ps.pose.orientation.w = std::cos(0.5 * r.yaw);
    path.poses.push_back(ps);
  }
  return path;
}

}  // namespace dr
