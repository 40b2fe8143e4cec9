#include "race/perception_stage.h"

#include "common/so3.h"

namespace dr {

void PerceptionStage::odometry(const Odometry& o) {
  if (!isValid(o.state)) return;
  odom_.push_back({o.state, o.pose_covariance});
  while (odom_.size() > 2 && odom_.back().state.t - odom_.front().state.t > kHistory) odom_.pop_front();
}

bool PerceptionStage::beacons(double t, const std::vector<MarkerPixel>& markers) {
  const PoseSample* seen_from = poseNearest(odom_, t, kMaxPoseGap);
  if (!seen_from) return false;
  // The pose at the render time: the nearest odometry carried over the gap by its velocity and body rate (no gap
  // in lockstep; in realtime a frame can come before the odometry of its stamp).
  const VehicleState& s = seen_from->state;
  const double gap = t - s.t;
  perception_.update(t, markers, s.p + s.v * gap, turned(s.q, s.w, gap), seen_from->covariance);
  return true;
}

std::vector<GateEstimateView> PerceptionStage::gates() const {
  std::vector<GateEstimateView> out;
  for (const auto& e : perception_.estimates())
    out.push_back({e.name, e.corners, e.center, perception_.uncertainty(e), e.accepted, e.rejected, e.last_update});
  return out;
}

}  // namespace dr
