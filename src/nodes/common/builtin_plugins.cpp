#include "common/builtin_plugins.h"

#include <ros/console.h>

namespace dr {

void BuiltinController::initialize(ros::NodeHandle& pnh, const ControlLimits& limits) {
  std::string config;
  if (!pnh.getParam("config", config))
    throw ConfigError(pnh.resolveName("config") + ": required (the path of config/controller.yaml)");
  c_ = makeController(kind_, YamlFile::load(config), limits);
}

void MinSnapShortHorizonPlugin::initialize(ros::NodeHandle&, const PlannerParams& params) {
  planner_ = std::make_unique<ShortHorizonPlanner>(params);
}

bool MinSnapShortHorizonPlugin::update(const Trajectory& long_traj, const VehicleState& s, Trajectory* out) {
  return planner_->update(long_traj, s, out);
}

void MinAccelerationLongHorizonPlugin::initialize(ros::NodeHandle&, const PlannerParams& params,
                                                  const std::vector<std::string>& gates,
                                                  const std::vector<Corners>& nominal) {
  tracker_ = std::make_unique<LongHorizonTracker>(params, gates, nominal);
}

bool MinAccelerationLongHorizonPlugin::setGateCorners(int slot, const Corners& c, double uncertainty) {
  return slot >= 0 && tracker_->setGateCorners(static_cast<size_t>(slot), c, uncertainty);
}

std::vector<Eigen::Vector3d> MinAccelerationLongHorizonPlugin::waypoints() const {
  std::vector<Eigen::Vector3d> out;
  for (const PathWaypoint& w : tracker_->planner().waypoints()) out.push_back(w.p);
  return out;
}

RateThrustCommand PluginController::compute(const VehicleState& state, const FlatReference& ref) {
  if (!isValid(state) || !isValid(ref)) return hoverCommand(limits_, state.t);
  try {
    return applyLimits(plugin_->compute(state, ref), limits_);
  } catch (const std::exception& e) {
    ROS_ERROR_THROTTLE(1.0, "controller plugin %s: %s: level hover", type_.c_str(), e.what());
    return hoverCommand(limits_, state.t);
  }
}

}  // namespace dr
