#include "common/trajectory_msg.h"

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

}  // namespace dr
