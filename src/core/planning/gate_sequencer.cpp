#include "planning/gate_sequencer.h"

#include <cmath>
#include <utility>

namespace dr {

std::vector<GateWaypoint> GateSequencer::remaining() const {
  if (finished()) return {};
  return std::vector<GateWaypoint>(gates_.begin() + next_, gates_.end());
}

bool GateSequencer::update(const Eigen::Vector3d& p) {
  if (!p.allFinite()) return false;
  const bool had_prev = std::exchange(have_prev_, true);
  const Eigen::Vector3d prev = std::exchange(prev_, p);
  if (!had_prev || finished()) return false;
  const GateWaypoint& g = gates_[next_];
  const double s0 = (prev - g.center).dot(g.normal), s1 = (p - g.center).dot(g.normal);
  if (!(s0 < 0.0 && s1 >= 0.0)) return false;  // crossed the plane in the flight direction
  const Eigen::Vector3d x = prev + (s0 / (s0 - s1)) * (p - prev) - g.center;
  if (!(std::abs(x.dot(gateWidthAxis(g))) <= g.half_width + margin_ &&
        std::abs(x.dot(gateHeightAxis(g))) <= g.half_height + margin_))
    return false;
  ++next_;
  return true;
}

}  // namespace dr
