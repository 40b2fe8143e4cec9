// The perception stage: odometry and beacon frames in, gate estimates out. A frame is seen from the odometry
// nearest to its stamp (frames arrive camera.latency after their render).
#pragma once
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "perception/gate_perception.h"
#include "race/estimator_stage.h"

namespace dr {

// A gate estimate as the stage publishes it (drone_racing/GateEstimate).
struct GateEstimateView {
  std::string name;
  GateCorners corners;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double uncertainty = 0.0;  // m, GatePerception::uncertainty
  uint32_t accepted = 0, rejected = 0;
  double last_update = 0.0;  // s, 0: never measured
};

class PerceptionStage {
 public:
  static constexpr double kHistory = 0.5;     // s of odometry kept
  static constexpr double kMaxPoseGap = 0.1;  // s, the largest gap from a frame's stamp to its odometry
  explicit PerceptionStage(GatePerception perception) : perception_(std::move(perception)) {}

  void odometry(const Odometry& o);
  // A beacon frame rendered at t; false (not used) with no odometry within kMaxPoseGap of t.
  bool beacons(double t, const std::vector<MarkerPixel>& markers);
  // The estimates, one per race gate in race order (a gate passed again has one).
  std::vector<GateEstimateView> gates() const;

  bool haveOdometry() const { return !odom_.empty(); }
  double latestOdometry() const { return odom_.empty() ? -1e300 : odom_.back().state.t; }
  GatePerception& perception() { return perception_; }
  const GatePerception& perception() const { return perception_; }

 private:
  GatePerception perception_;
  std::deque<PoseSample> odom_;
};

}  // namespace dr
