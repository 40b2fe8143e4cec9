// The two planning stages around their planners (built-in or plugins: planning/long_horizon.h LongHorizon,
// planning/short_horizon.h ShortHorizon).
#pragma once

#include <deque>
#include <optional>

#include "estimation/drag_estimator.h"
#include "planning/long_horizon.h"
#include "planning/short_horizon.h"
#include "race/perception_stage.h"

namespace dr {

// Gate estimates and odometry in, the long trajectory out. The re-plans of a control tick: after gate estimates
// arrived, when the drone just passed a gate or there is no trajectory yet, and when the drag estimate moved a step
// (long_horizon.drag_prior_std > 0: the IMU's body-x/y force with the odometry, estimation/drag_estimator.h).
class LongHorizonStage {
 public:
  LongHorizonStage(LongHorizon* planner, const std::vector<std::string>& race_gates, const PlannerParams& params);

  // Estimates of race gates, each for every slot the race flies it (others are ignored). Returns the names of
  // those the planner refused (not finite, degenerate); a re-plan is due at the next tick.
  std::vector<std::string> gates(const std::vector<GateEstimateView>& estimates);
  // An odometry; it pairs with the IMU samples not yet paired that are not newer than it.
  void odometry(const VehicleState& s);
  // An IMU sample (s; body specific force, m/s^2) for the drag estimate (none when off); false: not finite, refused.
  bool imu(double t, const Eigen::Vector3d& accel);
  // The planner takes the latest state; true when the drone just passed a gate.
  bool advance() { return have_latest_ && planner_->updateState(latest_); }
  // A control tick's re-plans; true when a new trajectory was made.
  bool tick();
  // A re-plan now. NoState: no odometry yet; Finished: every gate passed and nothing planned (a planner may plan
  // its stop after the last gate); Failed: the planner failed or threw (error()), the last trajectory kept.
  enum class Outcome { Planned, NoState, Finished, Failed };
  Outcome plan();

  Outcome lastOutcome() const { return last_; }
  const Trajectory& trajectory() const { return planner_->trajectory(); }
  const std::string& error() const { return error_; }
  int replans() const { return replans_; }
  int failed() const { return failed_; }
  // The drag the planner was last given (1/m; NaN: the configured one), and the estimator (none when off).
  double drag() const { return drag_; }
  const DragEstimator* dragEstimator() const { return drag_estimator_ ? &*drag_estimator_ : nullptr; }

 private:
  LongHorizon* planner_;
  std::optional<DragEstimator> drag_estimator_;
  double drag_ = NAN;
  bool drag_pending_ = false;
  std::deque<std::pair<double, Eigen::Vector3d>> imu_;  // samples not yet paired (at most kMaxImu)
  static constexpr size_t kMaxImu = 256;
  std::map<std::string, std::vector<int>> slots_;  // gate -> its places in the race (laps, repeats)
  VehicleState latest_;
  bool have_latest_ = false, gates_pending_ = false;
  Outcome last_ = Outcome::NoState;
  int replans_ = 0, failed_ = 0;
  std::string error_;
};

// Odometry and the long trajectory in, the flat reference out.
class ShortHorizonStage {
 public:
  explicit ShortHorizonStage(ShortHorizon* planner) : planner_(planner) {}
  void longTrajectory(Trajectory t) { long_ = std::move(t); }
  // The reference at the odometry's time. Odometry carries no acceleration: the drone's is the short trajectory's
  // (else the long one's). Updated: from a new short trajectory; Kept: the update failed or threw (error()), from
  // the last one; None: no long trajectory yet, no short one, or not finite.
  enum class Outcome { Updated, Kept, None };
  Outcome reference(VehicleState s, FlatReference* ref);

  const Trajectory& shortTrajectory() const { return short_; }
  const Trajectory& longTrajectory() const { return long_; }
  const std::string& error() const { return error_; }

 private:
  ShortHorizon* planner_;
  Trajectory long_, short_;
  std::string error_;
};

}  // namespace dr
