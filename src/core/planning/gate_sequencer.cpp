#include "planning/gate_sequencer.h"

#include <cmath>

namespace dr {

std::vector<GateWaypoint> GateSequencer::remaining() const {
  if (finished()) return {};
  return std::vector<GateWaypoint>(gates_.begin() + next_, gates_.end());
}

bool GateSequencer::update(const Eigen::Vector3d& p) {
  if (!p.allFinite()) return false;
  bool advanced = false;
  if (have_prev_ && !finished()) {
    const GateWaypoint& g = gates_[next_];
    const double s0 = (prev_ - g.center).dot(g.normal), s1 = (p - g.center).dot(g.normal);
    if (s0 < 0.0 && s1 >= 0.0) {  // crossed the plane in the flight direction
      const Eigen::Vector3d x = prev_ + (s0 / (s0 - s1)) * (p - prev_) - g.center;
      if (std::abs(x.dot(gateWidthAxis(g))) <= g.half_width + margin_ &&
          std::abs(x.dot(gateHeightAxis(g))) <= g.half_height + margin_) {
        ++next_;
        advanced = true;
      }
    }
  }
  prev_ = p;
  have_prev_ = true;
  return advanced;
}

}  // namespace dr
