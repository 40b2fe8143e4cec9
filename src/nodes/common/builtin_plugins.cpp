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
  return tracker_->setGateCorners(slot, c, uncertainty);
}

}  // namespace dr
