// Long-horizon planner node (thesis ch. 5 / 7): minimum-acceleration spline from the
// estimated state through every remaining race gate, re-solved on each gate update
// and on a timer (>= 60 Hz). Lockstep (~lockstep): re-solved exactly when the batch racer does
// (race/race_stack.cpp): on each beacon frame's gate update, and at a control tick when a gate was
// passed or there is no trajectory yet; at most one trajectory per tick.
//   params: ~config (config/planner.yaml); /uav/gate_names, /uav/GateN/nominal_location
//   in:  /drone_racing/odometry (nav_msgs/Odometry), /drone_racing/gate_estimates
//   out: /drone_racing/long_horizon/trajectory, /drone_racing/long_horizon/path,
//        /drone_racing/long_horizon/waypoints (MarkerArray)
#include <pluginlib/class_list_macros.hpp>
#include <drone_racing/GateEstimateArray.h>
#include <drone_racing/PolynomialTrajectory.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>

#include <map>
#include <memory>
#include <optional>

#include "common/builtin_plugins.h"
#include "common/lockstep.h"
#include "common/node_main.h"
#include "common/ros_common.h"
#include "common/trajectory_msg.h"
#include "planning/long_horizon.h"

namespace dr {

class LongHorizonNode {
 public:
  LongHorizonNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& name) {
    params_ = PlannerParams::fromYaml(loadConfigParam(pnh, "config"));
    loadNominalGates(nh, pnh);
    lockstep_ = std::make_unique<Lockstep>(nh, pnh.param("lockstep", false),
                                           std::vector<std::string>{"sim_bridge", "state_estimator",
                                                                    "gate_perception"}, 1.0, name);
    traj_out_ = lockstep_->advertise<drone_racing::PolynomialTrajectory>("/drone_racing/long_horizon/trajectory", 1);
    // Latched: an rviz that subscribes after the last re-plan (late start, the race's end) still draws it.
    path_pub_ = nh.advertise<nav_msgs::Path>("/drone_racing/long_horizon/path", 1, true);
    marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("/drone_racing/long_horizon/waypoints", 1);
    odom_sub_ = lockstep_->subscribe<nav_msgs::Odometry>("/drone_racing/odometry", "state_estimator",
                                                         [this](const nav_msgs::Odometry& m) { onOdometry(m); }, 10);
    gates_sub_ = lockstep_->subscribe<drone_racing::GateEstimateArray>(
        "/drone_racing/gate_estimates", "gate_perception",
        [this](const drone_racing::GateEstimateArray& m) { onGates(m); }, 10);
    if (lockstep_->enabled())
      lockstep_->setTickHandler([this](const ros::Time& t) { onTick(t); });
    else
      timer_ = nh.createTimer(ros::Duration(1.0 / params_.long_horizon.rate), [this](const ros::TimerEvent&) { plan(); });
  }

 private:
  // Nominal gates, in race order, as the simulator's rosparams give them.
  // ~plugin (pkg/Type, drone_racing/plugins.h): a long horizon from pluginlib instead of the built-in one.
  void loadNominalGates(ros::NodeHandle& nh, ros::NodeHandle& pnh) {
    const RaceGateParams gates = loadRaceGateParams(nh);
    for (size_t i = 0; i < gates.names.size(); ++i) index_[gates.names[i]].push_back(static_cast<int>(i));
    tracker_ = pluginOrBuiltin<drone_racing::LongHorizonPlugin, MinAccelerationLongHorizonPlugin>(
        pnh, "drone_racing::LongHorizonPlugin", &loader_);
    tracker_->initialize(pnh, params_, gates.names, gates.corners);
    ROS_INFO("long_horizon_planner: %zu race gates", gates.names.size());
  }

  void onOdometry(const nav_msgs::Odometry& m) {
    VehicleState s = fromMsg(m);
    if (!isValid(s)) {
      odom_drops_.drop("non-finite odometry");
      return;
    }
    if (lockstep_->enabled()) {
      latest_ = s;  // used at the tick (the last one handed over is the tick's)
      return;
    }
    tracker_->updateState(s);
  }

  // Lockstep: the batch racer's calls, in its order (RaceStack::onMarkers, then RaceStack::command).
  void onTick(const ros::Time&) {
    bool planned = false;
    if (gates_this_tick_) {
      gates_this_tick_ = false;
      if (latest_) tracker_->updateState(*latest_);
      planned = solve() || planned;
    }
    if (latest_ && (tracker_->updateState(*latest_) || tracker_->trajectory().empty())) planned = solve() || planned;
    if (planned) publish();
  }

  void onGates(const drone_racing::GateEstimateArray& m) {
    bool changed = false;
    for (const auto& e : m.gates) {
      auto it = index_.find(e.name);
      if (it == index_.end()) continue;
      if (e.corners.size() != 4) {
        gate_drops_.drop("gate " + e.name + " estimate without 4 corners");
        continue;
      }
      drone_racing::LongHorizonPlugin::Corners c;
      for (int i = 0; i < 4; ++i) c[i] = {e.corners[i].x, e.corners[i].y, e.corners[i].z};
      bool ok = true;
      for (int slot : it->second) ok = tracker_->setGateCorners(slot, c, e.uncertainty) && ok;  // each time the race passes it
      if (!ok) {
        gate_drops_.drop("gate " + e.name + " estimate not finite or degenerate (corners or uncertainty " +
                         std::to_string(e.uncertainty) + ")");
        continue;
      }
      changed = true;
    }
    if (lockstep_->enabled()) {
      gates_this_tick_ = true;  // re-planned at the tick, changed or not (as the batch racer)
      return;
    }
    if (changed) plan();
  }

  void plan() {
    if (solve()) publish();
  }

  bool solve() {
    if (!tracker_->haveState()) {
      DR_WARN_THROTTLE(2.0, "long_horizon_planner: no odometry yet on /drone_racing/odometry, not planning");
      return false;
    }
    if (tracker_->finished()) {
      DR_WARN_THROTTLE(5.0, "long_horizon_planner: all gates passed, nothing left to plan");
      return false;
    }
    bool ok = false;
    try {
      ok = tracker_->plan();
    } catch (const std::exception& e) {
      DR_ERROR_THROTTLE(1.0, "long_horizon_planner: the planner threw: %s", e.what());
    }
    if (!ok) {
      DR_WARN_THROTTLE(1.0, "long_horizon_planner: solve failed, keeping the last trajectory");
      return false;
    }
    if (!tracker_->withinLimits())
      DR_WARN_THROTTLE(2.0, "long_horizon_planner: time allocation did not reach the limits (boundary state)");
    return true;
  }

  void publish() {
    const Trajectory& tr = tracker_->trajectory();
    const auto msg = toMsg(tr, static_cast<uint32_t>(tracker_->nextGate()));
    lockstep_->publish(traj_out_, msg);
    if (!lockstep_->enabled()) lockstep_->tickDone(msg.header.stamp);
    const ros::Time now = ros::Time::now();
    if ((now - last_path_).toSec() > 0.1 || now < last_path_) {
      last_path_ = now;
      const nav_msgs::Path path = toPathMsg(tr, 0.05, ros::Time(tr.t0()));
      path_pub_.publish(path);
    }
    if (marker_pub_.getNumSubscribers() > 0) {
      visualization_msgs::MarkerArray ma;
      visualization_msgs::Marker mk;
      mk.header.frame_id = "world";
      mk.header.stamp = now;
      mk.ns = "long_horizon_waypoints";
      mk.id = 0;
      mk.type = visualization_msgs::Marker::SPHERE_LIST;
      mk.action = visualization_msgs::Marker::ADD;
      mk.pose.orientation.w = 1.0;
      mk.scale.x = mk.scale.y = mk.scale.z = 0.2;
      mk.color.r = 1.0;
      mk.color.g = 0.5;
      mk.color.a = 1.0;
      for (const Eigen::Vector3d& w : tracker_->waypoints()) {
        geometry_msgs::Point p;
        p.x = w.x();
        p.y = w.y();
        p.z = w.z();
        mk.points.push_back(p);
      }
      ma.markers.push_back(mk);
      marker_pub_.publish(ma);
    }
  }

  PlannerParams params_;
  std::unique_ptr<pluginlib::ClassLoader<drone_racing::LongHorizonPlugin>> loader_;  // outlives tracker_
  boost::shared_ptr<drone_racing::LongHorizonPlugin> tracker_;
  std::map<std::string, std::vector<int>> index_;  // gate -> its places in the race (laps, repeats)
  DropCounter odom_drops_{"odometry"}, gate_drops_{"gate estimate"};
  std::unique_ptr<Lockstep> lockstep_;
  int traj_out_ = 0;
  std::optional<VehicleState> latest_;
  bool gates_this_tick_ = false;
  ros::Publisher path_pub_, marker_pub_;
  ros::Subscriber odom_sub_, gates_sub_;
  ros::Timer timer_;
  ros::Time last_path_;
};

}  // namespace dr

namespace dr {
using LongHorizonPlannerNodelet = NodeletOf<LongHorizonNode>;
int long_horizon_plannerMain(int argc, char** argv) { return runNode<LongHorizonNode>(argc, argv, "long_horizon_planner"); }
}  // namespace dr
PLUGINLIB_EXPORT_CLASS(dr::LongHorizonPlannerNodelet, nodelet::Nodelet)
