// The racer: the five stages wired as the node graph wires them, driven by the events the nodes receive (truth pose /
// IMU / pose sensor, beacon frames, ranges, control ticks) at the same rates. The headless batch racer flies it against
// the simulator core; each rule of the race lives in its stage (race/*_stage.h), called by the nodes too.
#pragma once
#include <memory>

#include "race/config_files.h"
#include "race/controller_stage.h"
#include "race/estimator_stage.h"
#include "race/perception_stage.h"
#include "race/planning_stages.h"

namespace dr {

// The configuration files of a race (the same files race.launch passes to the nodes).
struct RaceConfig {
  std::string vehicle, controller_file, profile, perception_file, estimator_file;
  std::string controller = "geometric";        // geometric | small_angle
  std::string estimator = "pose_differencing";  // pose_differencing | ekf | vio
  int control_decimation = 4;                   // controller every k-th physics/IMU step
  // Files relative to the repository's config/ folder.
  static RaceConfig defaults(const std::string& config_dir);
};

class RaceStack {
 public:
  RaceStack(const RaceConfig& config, const std::map<std::string, GateCorners>& nominal_gates,
            const std::vector<std::string>& race_gates, const Eigen::Vector3d& start);

  // Estimator inputs.
  void onTruthPose(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q);  // pose_differencing
  void onImu(double t, const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro);
  void onPoseMeasurement(double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                         const Eigen::Matrix<double, 6, 6>& cov);  // ekf
  // Estimator vio: the gates' perturbation bounds (|dx|, |dy|, |dz| m, |yaw| rad; a gate missing is
  // fixed) and the start pose, at time t at rest. No-op in the other modes.
  void startVio(double t, const std::map<std::string, Eigen::Vector4d>& bounds, const Eigen::Vector3d& p0,
                const Eigen::Quaterniond& q0);
  void startEkf(double t, const Eigen::Vector3d& p0, const Eigen::Quaterniond& q0);  // ekf: the start pose at t, before any pose
  void onRange(double t, double range);  // m along body -z, +inf when nothing is in range (vio)
  // A beacon frame: perception (vio: the estimator's joint gates); the long horizon takes the gates at the
  // next control tick.
  void onMarkers(double t, const std::vector<MarkerPixel>& markers);
  // A control tick at time t: estimator, long horizon, short horizon, controller. Always fills *cmd (level
  // hover before the first state); false while there is no odometry.
  bool command(double t, RateThrustCommand* cmd);

  // Diagnostic (batch_racer --known-gates, never a race node): the planner takes these corners for the race
  // gates instead of perception's estimates, from now on. certain: with uncertainty 0 (every gate known from
  // the start); perceived: with perception's uncertainty (its speed cap, held pieces and centred crossings until
  // a gate is seen, at the true positions). Perception still runs; its estimates are not used.
  enum class KnownGates { Off, Certain, Perceived };
  void setKnownGates(const std::map<std::string, GateCorners>& truth, KnownGates mode);

  const GatePerception& perception() const { return perception_.perception(); }
  const LongHorizonTracker& longHorizon() const { return tracker_; }
  const FlatReference& reference() const { return controller_.lastReference(); }
  const ControllerStage& controller() const { return controller_; }
  const StateEstimator& estimator() const { return estimator_.estimator(); }
  int replans() const { return long_.replans(); }
  int failedPlans() const { return long_.failed(); }
  const LongHorizonStage& longStage() const { return long_; }
  const RaceConfig& config() const { return config_; }

 private:
  void route(const std::optional<Odometry>& o);  // an odometry to perception and the planners
  void handGates();  // the race gates (perception's, or setKnownGates' truth) to the long horizon
  RaceConfig config_;
  PlannerParams planner_params_;
  EstimatorStage estimator_;
  PerceptionStage perception_;
  LongHorizonTracker tracker_;
  ShortHorizonPlanner short_planner_;
  LongHorizonStage long_;
  ShortHorizonStage short_;
  ControllerStage controller_;
  std::optional<Odometry> latest_;
  bool gates_pending_ = false;
  std::map<std::string, GateCorners> nominal_;
  std::map<std::string, GateCorners> known_;  // setKnownGates()
  KnownGates known_mode_ = KnownGates::Off;
};

}  // namespace dr
