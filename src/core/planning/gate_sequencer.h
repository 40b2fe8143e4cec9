// Tracks the next race gate from the estimated position: the next gate is passed when the drone crosses its plane
// (along the normal) inside its opening enlarged by margin. The racer never sees the referee.
#pragma once
#include "planning/gates.h"

namespace dr {

class GateSequencer {
 public:
  explicit GateSequencer(double margin) : margin_(margin) {}
  // Race gates in order (e.g. refreshed estimates); the progress index is kept.
  void setGates(const std::vector<GateWaypoint>& gates) { gates_ = gates; }
  // Feeds one position; returns true if it completed a crossing of the next gate.
  bool update(const Eigen::Vector3d& p);
  int nextIndex() const { return next_; }
  bool finished() const { return next_ >= static_cast<int>(gates_.size()); }
  std::vector<GateWaypoint> remaining() const;

 private:
  double margin_;
  std::vector<GateWaypoint> gates_;
  int next_ = 0;
  bool have_prev_ = false;
  Eigen::Vector3d prev_ = Eigen::Vector3d::Zero();
};

}  // namespace dr
