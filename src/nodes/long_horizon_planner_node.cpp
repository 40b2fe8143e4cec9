// Long-horizon planner node (thesis ch. 5 / 7): the long-horizon stage (race/planning_stages.h: a
// minimum-acceleration spline from the estimated state through every remaining race gate). Realtime: re-solved
// on each gate update and on a timer (>= 60 Hz). Lockstep (~lockstep): the stage's re-plans of a control tick, as
// the batch racer's; at most one trajectory per tick.
//   params: ~profile (config/profiles/), ~plugin; /uav/gate_names, /uav/GateN/nominal_location
//   in:  /drone_racing/odometry (nav_msgs/Odometry), /drone_racing/gate_estimates, /uav/sensors/imu (the drag
//        estimate; only with the profile's long_horizon.drag_prior_std > 0)
//   out: /drone_racing/long_horizon/trajectory, /drone_racing/long_horizon/path,
//        /drone_racing/long_horizon/waypoints (MarkerArray)
#include <drone_racing/GateEstimateArray.h>
#include <sensor_msgs/Imu.h>
#include <visualization_msgs/MarkerArray.h>

#include <memory>

#include "common/builtin_plugins.h"
#include "common/lockstep.h"
#include "common/node_main.h"
#include "common/ros_common.h"
#include "race/planning_stages.h"

namespace dr {

class LongHorizonNode {
 public:
  LongHorizonNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& name) {
    params_ = PlannerParams::fromYaml(loadConfigParam(pnh, "profile", ConfigKind::Profile));
    // Nominal gates, in race order, as the simulator's rosparams give them.
    // ~plugin (pkg/Type, drone_racing/plugins.h): a long horizon from pluginlib instead of the built-in one.
    const RaceGateParams gates = loadRaceGateParams(nh);
    tracker_ = pluginOrBuiltin<drone_racing::LongHorizonPlugin, MinAccelerationLongHorizonPlugin>(
        pnh, "drone_racing::LongHorizonPlugin", &loader_);
    tracker_->initialize(pnh, params_, gates.names, gates.corners);
    stage_ = std::make_unique<LongHorizonStage>(tracker_.get(), gates.names, params_);
    ROS_INFO("long_horizon_planner: %zu race gates", gates.names.size());
    lockstep_ = std::make_unique<Lockstep>(nh, pnh.param("lockstep", false),
                                           std::vector<std::string>{"sim_bridge", "state_estimator",
                                                                    "gate_perception"}, 1.0, name);
    traj_out_ = lockstep_->advertise<drone_racing::PolynomialTrajectory>("/drone_racing/long_horizon/trajectory", 1);
    // Latched: an rviz that subscribes after the last re-plan (late start, the race's end) still draws it.
    path_pub_ = nh.advertise<nav_msgs::Path>("/drone_racing/long_horizon/path", 1, true);
    marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("/drone_racing/long_horizon/waypoints", 1);
    lockstep_->subscribe("/drone_racing/odometry", "state_estimator", &LongHorizonNode::onOdometry, this, 10);
    lockstep_->subscribe("/drone_racing/gate_estimates", "gate_perception", &LongHorizonNode::onGates, this, 10);
    if (stage_->dragEstimator()) lockstep_->subscribe("/uav/sensors/imu", "sim_bridge", &LongHorizonNode::onImu, this, 200);
    if (lockstep_->enabled())
      lockstep_->setTickHandler([this](const ros::Time& t) { onTick(t); });
    else
      timer_ = nh.createTimer(ros::Duration(1.0 / params_.long_horizon.rate), [this](const ros::TimerEvent&) { plan(); });
  }

 private:
  void onOdometry(const nav_msgs::Odometry& m) {
    const VehicleState s = fromMsg(m);
    if (!isValid(s)) {
      odom_drops_.drop("non-finite odometry");
      return;
    }
    stage_->odometry(s);
    if (!std::isnan(stage_->drag()) && stage_->drag() != drag_) {
      drag_ = stage_->drag();
      ROS_INFO("long_horizon_planner: plans with the drag estimated in flight, %.4f 1/m (configured %.4f)", drag_,
               params_.limits.drag_coefficient);
    }
    if (!lockstep_->enabled()) stage_->advance();
  }

  void onImu(const sensor_msgs::Imu& m) {
    if (!stage_->imu(m.header.stamp.toSec(), toEigen(m.linear_acceleration))) imu_drops_.drop("non-finite IMU sample");
  }

  void onTick(const ros::Time&) {
    const bool planned = stage_->tick();
    report();
    if (planned) publish();
  }

  void onGates(const drone_racing::GateEstimateArray& m) {
    std::vector<GateEstimateView> gates;
    for (const auto& e : m.gates) {
      if (e.corners.size() != 4) {
        gate_drops_.drop("gate " + e.name + " estimate without 4 corners");
        continue;
      }
      GateEstimateView& g = gates.emplace_back();
      g.name = e.name;
      for (int i = 0; i < 4; ++i) g.corners[i] = toEigen(e.corners[i]);
      g.uncertainty = e.uncertainty;
    }
    const std::vector<std::string> refused = stage_->gates(gates);
    for (const std::string& n : refused) gate_drops_.drop("gate " + n + " estimate not finite or degenerate");
    if (!lockstep_->enabled() && refused.size() < gates.size()) plan();
  }

  void plan() {
    stage_->plan();
    report();
    if (stage_->lastOutcome() == LongHorizonStage::Outcome::Planned) publish();
  }

  void report() {
    using O = LongHorizonStage::Outcome;
    switch (stage_->lastOutcome()) {
      case O::NoState: DR_WARN_THROTTLE(2.0, "long_horizon_planner: no odometry yet on /drone_racing/odometry, not planning"); break;
      case O::Finished: DR_WARN_THROTTLE(5.0, "long_horizon_planner: all gates passed, nothing left to plan"); break;
      case O::Failed:
        DR_WARN_THROTTLE(1.0, "long_horizon_planner: solve failed, keeping the last trajectory %s", stage_->error().c_str());
        break;
      case O::Planned:
        if (!tracker_->withinLimits())
          DR_WARN_THROTTLE(2.0, "long_horizon_planner: time allocation did not reach the limits (boundary state)");
        break;
    }
  }

  void publish() {
    const Trajectory& tr = tracker_->trajectory();
    const auto msg = toMsg(tr, static_cast<uint32_t>(tracker_->nextGate()));
    lockstep_->publish(traj_out_, msg);
    if (!lockstep_->enabled()) lockstep_->tickDone(msg.header.stamp);
    const ros::Time now = ros::Time::now();
    if ((now - last_path_).toSec() > 0.1 || now < last_path_) {
      last_path_ = now;
      path_pub_.publish(toPathMsg(tr, 0.05, ros::Time(tr.t0())));
    }
    if (marker_pub_.getNumSubscribers() > 0) {
      visualization_msgs::MarkerArray ma;
      visualization_msgs::Marker& mk = ma.markers.emplace_back(worldMarker(
          "long_horizon_waypoints", 0, visualization_msgs::Marker::SPHERE_LIST, 0.2, 1.0f, 0.5f, 0.0f, 1.0f));
      mk.header.stamp = now;
      for (const Eigen::Vector3d& w : tracker_->waypoints()) mk.points.push_back(toPoint(w));
      marker_pub_.publish(ma);
    }
  }

  PlannerParams params_;
  std::unique_ptr<pluginlib::ClassLoader<drone_racing::LongHorizonPlugin>> loader_;  // outlives tracker_
  boost::shared_ptr<drone_racing::LongHorizonPlugin> tracker_;
  std::unique_ptr<LongHorizonStage> stage_;
  DropCounter odom_drops_{"odometry"}, gate_drops_{"gate estimate"}, imu_drops_{"IMU"};
  std::unique_ptr<Lockstep> lockstep_;
  int traj_out_ = 0;
  ros::Publisher path_pub_, marker_pub_;
  ros::Timer timer_;
  ros::Time last_path_;
  double drag_ = NAN;  // the drag last reported
};

}  // namespace dr

DR_NODE(LongHorizonNode, LongHorizonPlannerNodelet, long_horizon_planner)
