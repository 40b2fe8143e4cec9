// The racer: every racing module composed in one object, driven by the same events
// the nodes receive (truth pose / IMU / pose sensor, beacon frames, control ticks) at
// the same rates. The headless batch racer flies it against the simulator core; it is
// a composition of the core classes, never a second implementation of one.
#pragma once
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/config.h"
#include "common/types.h"
#include "control/controller.h"
#include "estimation/state_estimator.h"
#include "perception/gate_perception.h"
#include "planning/long_horizon.h"
#include "planning/short_horizon.h"

namespace dr {

// The configuration files of a race (the same files race.launch passes to the nodes).
struct RaceConfig {
  std::string vehicle, controller_file, planner_file, perception_file, estimator_file;
  std::string controller = "geometric";        // geometric | small_angle
  std::string estimator = "pose_differencing";  // pose_differencing | ekf | vio
  int control_decimation = 4;                   // controller every k-th physics/IMU step
  double arm_duration = 0.2;                    // s, thrust >= arming thrust after the first command (controller node ~arm_duration)
  // Files relative to the repository's config/ folder.
  static RaceConfig defaults(const std::string& config_dir);
};

class RaceStack {
 public:
  RaceStack(const RaceConfig& config, const std::map<std::string, GateCorners>& nominal_gates,
            const std::vector<std::string>& race_gates, const Eigen::Vector3d& start);

  // The perception node's odometry look-up: history kept (s) and the largest gap to a frame's stamp.
  static constexpr double kOdometryHistory = 0.5, kMaxPoseGap = 0.1;

  // Estimator inputs.
  void onTruthPose(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q);  // pose_differencing
  void onImu(double t, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro);
  void onPoseMeasurement(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                         const Eigen::Matrix<double, 6, 6>& cov);  // ekf
  // Estimator vio: the gates' perturbation bounds (|dx|, |dy|, |dz| m, |yaw| rad; a gate missing is
  // fixed) and the start pose, at time t at rest. No-op in the other modes.
  void startVio(double t, const std::map<std::string, Eigen::Vector4d>& bounds, const Eigen::Vector3d& p0,
                const Eigen::Quaterniond& q0);
  void onRange(double t, double range);  // m along body -z, +inf when nothing is in range (vio)
  // A beacon frame: perception (vio: the estimator's joint gates), then the long horizon is re-solved.
  // (vio: the long horizon takes the gates at the next command(), as the planner node at its next tick.)
  void onMarkers(double t, const std::vector<MarkerPixel>& markers);
  // A control tick at time t: sequencer, short horizon, controller. Always fills *cmd
  // (hover thrust and zero rates when there is no state yet); false on that fail-safe.
  bool command(double t, RateThrustCommand* cmd);

  // Diagnostic (batch_racer --known-gates, never a race node): the planner takes these corners for the race
  // gates instead of perception's estimates, from now on. certain: with uncertainty 0 (every gate known from
  // the start); perceived: with perception's uncertainty (its speed cap, held pieces and centred crossings until
  // a gate is seen, at the true positions). Perception still runs; its estimates are not used.
  enum class KnownGates { Off, Certain, Perceived };
  void setKnownGates(const std::map<std::string, GateCorners>& truth, KnownGates mode);

  const GatePerception& perception() const { return perception_; }
  const LongHorizonTracker& longHorizon() const { return tracker_; }
  const Trajectory& longTrajectory() const { return tracker_.trajectory(); }
  const Trajectory& shortTrajectory() const { return short_; }
  const FlatReference& reference() const { return ref_; }
  const StateEstimator& estimator() const { return estimator_; }
  int replans() const { return replans_; }
  int failedPlans() const { return failed_plans_; }
  const RaceConfig& config() const { return config_; }

 private:
  void replan();
  void planWithGates();  // the race gates' estimates to the long horizon, then re-solve
  void handGates();      // the race gates (perception's, or setKnownGates' truth) to the long horizon
  bool odometry(double t, VehicleState* s) const;
  void recordOdometry(double t);
  RaceConfig config_;
  PlannerParams planner_params_;
  StateEstimator estimator_;
  GatePerception perception_;
  LongHorizonTracker tracker_;
  ShortHorizonPlanner short_planner_;
  std::unique_ptr<Controller> controller_;
  Trajectory short_;
  FlatReference ref_;
  double first_command_t_ = std::numeric_limits<double>::quiet_NaN();
  int replans_ = 0, failed_plans_ = 0;
  bool imu_seen_ = false;
  bool gates_pending_ = false;
  std::deque<PoseSample> odom_;          // odometry as the perception node has it (t = message stamp)
  std::vector<std::string> race_gates_;  // race order, every lap
  std::map<std::string, GateCorners> nominal_;
  std::map<std::string, GateCorners> known_;  // setKnownGates()
  KnownGates known_mode_ = KnownGates::Off;
};

}  // namespace dr
