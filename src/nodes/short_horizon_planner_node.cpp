// Short-horizon planner node (thesis 6.3 / 7): on each odometry message on the control grid, the
// short-horizon stage's reference (race/planning_stages.h: a minimum-snap spline over the next t_h of the
// long-horizon trajectory from the drone's state), published at the odometry's stamp.
//   params: ~profile (config/profiles/), ~vehicle, ~decimation, ~plugin
//   in:  /drone_racing/odometry, /drone_racing/long_horizon/trajectory
//   out: /drone_racing/reference (drone_racing/FlatReference), /drone_racing/short_horizon/path
#include <memory>

#include "common/builtin_plugins.h"
#include "common/lockstep.h"
#include "common/node_main.h"
#include "common/ros_common.h"
#include "race/planning_stages.h"

namespace dr {

class ShortHorizonNode {
 public:
  ShortHorizonNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& name) {
    params_ = PlannerParams::fromYaml(loadConfigParam(pnh, "profile", ConfigKind::Profile));
    // ~plugin (pkg/Type, drone_racing/plugins.h): a short horizon from pluginlib instead of the built-in one.
    planner_ = pluginOrBuiltin<drone_racing::ShortHorizonPlugin, MinSnapShortHorizonPlugin>(
        pnh, "drone_racing::ShortHorizonPlugin", &loader_);
    planner_->initialize(pnh, params_);
    stage_ = std::make_unique<ShortHorizonStage>(planner_.get());
    // Plan on the odometry messages whose stamps fall on the controller's ticks (every
    // `decimation`-th step of the vehicle's integration.dt), as the controller node does.
    decimation_ = decimationParam(pnh, params_.short_horizon.decimation);
    std::string vehicle;
    if (pnh.getParam("vehicle", vehicle))
      dt_ = loadConfig(vehicle, ConfigKind::Vehicle).child("integration").getDouble("dt", 1e-5, 0.1);
    // Lockstep: a tick's long-horizon trajectory is handed over before its odometry (as the batch
    // racer re-plans the long horizon before the short one).
    lockstep_ = std::make_unique<Lockstep>(nh, pnh.param("lockstep", false),
                                           std::vector<std::string>{"sim_bridge", "long_horizon_planner",
                                                                    "state_estimator"}, 1.0, name);
    ref_out_ = lockstep_->advertise<drone_racing::FlatReference>("/drone_racing/reference", 10);
    path_pub_ = nh.advertise<nav_msgs::Path>("/drone_racing/short_horizon/path", 1);
    lockstep_->subscribe("/drone_racing/long_horizon/trajectory", "long_horizon_planner",
                         &ShortHorizonNode::onLong, this, 2);
    lockstep_->subscribe("/drone_racing/odometry", "state_estimator", &ShortHorizonNode::onOdometry, this, 10);
  }

 private:
  void onLong(const drone_racing::PolynomialTrajectory& m) {
    Trajectory t;
    if (!fromMsg(m, &t)) {
      long_drops_.drop("malformed long-horizon trajectory (sizes, durations or non-finite values)");
      return;
    }
    stage_->longTrajectory(std::move(t));
  }

  void onOdometry(const nav_msgs::Odometry& m) {
    const VehicleState s = fromMsg(m);
    if (!onControlGrid(s.t, dt_, decimation_)) return;
    if (!isValid(s)) {
      odom_drops_.drop("non-finite odometry");
      return;
    }
    FlatReference ref;
    const ShortHorizonStage::Outcome out = stage_->reference(s, &ref);
    if (!stage_->error().empty()) DR_ERROR_THROTTLE(1.0, "short_horizon_planner: %s", stage_->error().c_str());
    if (out == ShortHorizonStage::Outcome::Kept)
      DR_WARN_THROTTLE(1.0, "short_horizon_planner: update failed, keeping the last short-horizon trajectory");
    if (out == ShortHorizonStage::Outcome::None) {
      DR_WARN_THROTTLE(2.0, "short_horizon_planner: no reference (%s)",
                       stage_->longTrajectory().empty() ? "no long-horizon trajectory yet" : "no short trajectory or not finite");
      return;
    }
    drone_racing::FlatReference msg = toMsg(ref);
    msg.header.stamp = m.header.stamp;
    lockstep_->publish(ref_out_, msg);
    if (!lockstep_->enabled()) lockstep_->tickDone(m.header.stamp);
    publishPath(m.header.stamp);
  }

  void publishPath(const ros::Time& stamp) {
    if (path_pub_.getNumSubscribers() == 0) return;
    if (!last_path_.isZero() && (stamp - last_path_).toSec() < 1.0 / params_.short_horizon.path_rate &&
        stamp >= last_path_)
      return;
    last_path_ = stamp;
    path_pub_.publish(toPathMsg(stage_->shortTrajectory(), 0.02, stamp));
  }

  PlannerParams params_;
  std::unique_ptr<pluginlib::ClassLoader<drone_racing::ShortHorizonPlugin>> loader_;  // outlives planner_
  boost::shared_ptr<drone_racing::ShortHorizonPlugin> planner_;
  std::unique_ptr<ShortHorizonStage> stage_;
  DropCounter odom_drops_{"odometry"}, long_drops_{"long-horizon trajectory"};
  std::unique_ptr<Lockstep> lockstep_;
  int ref_out_ = 0;
  ros::Publisher path_pub_;
  ros::Time last_path_;
  int decimation_ = 1;
  double dt_ = 1.0 / 960.0;
};

}  // namespace dr

DR_NODE(ShortHorizonNode, ShortHorizonPlannerNodelet, short_horizon_planner)
