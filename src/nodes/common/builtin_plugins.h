// The built-in controllers and planners behind the plugin interfaces of drone_racing/plugins.h (exported to
// pluginlib by src/plugins/export.cpp, plugins.xml), and loading a plugin by its type for a node.
#pragma once
#include <drone_racing/plugins.h>
#include <pluginlib/class_loader.hpp>
#include <ros/console.h>

#include <boost/make_shared.hpp>

#include <memory>
#include <string>

#include "common/config.h"
#include "control/controller.h"
#include "planning/long_horizon.h"
#include "planning/short_horizon.h"

namespace dr {

// controller_plugin:=drone_racing/GeometricController (or SmallAngleController): makeController() of ~config.
class BuiltinController : public drone_racing::ControllerPlugin {
 public:
  explicit BuiltinController(std::string kind) : kind_(std::move(kind)) {}
  void initialize(ros::NodeHandle& pnh, const ControlLimits& limits) override {
    std::string config;
    if (!pnh.getParam("config", config))
      throw ConfigError(pnh.resolveName("config") + ": required (the path of config/controller.yaml)");
    c_ = makeController(kind_, YamlFile::load(config), limits);
  }
  RateThrustCommand compute(const VehicleState& s, const FlatReference& r) override { return c_->compute(s, r); }

 private:
  std::string kind_;
  std::unique_ptr<Controller> c_;
};
struct GeometricControllerPlugin : BuiltinController {
  GeometricControllerPlugin() : BuiltinController("geometric") {}
};
struct SmallAngleControllerPlugin : BuiltinController {
  SmallAngleControllerPlugin() : BuiltinController("small_angle") {}
};

// The thesis's short horizon (planning/short_horizon.h).
class MinSnapShortHorizonPlugin : public drone_racing::ShortHorizonPlugin {
 public:
  void initialize(ros::NodeHandle&, const PlannerParams& params) override {
    planner_ = std::make_unique<ShortHorizonPlanner>(params);
  }
  bool update(const Trajectory& long_traj, const VehicleState& s, Trajectory* out) override {
    return planner_->update(long_traj, s, out);
  }

 private:
  std::unique_ptr<ShortHorizonPlanner> planner_;
};

// The thesis's long horizon with the gate sequencer (planning/long_horizon.h, LongHorizonTracker).
class MinAccelerationLongHorizonPlugin : public drone_racing::LongHorizonPlugin {
 public:
  void initialize(ros::NodeHandle&, const PlannerParams& params, const std::vector<std::string>& gates,
                  const std::vector<Corners>& nominal) override {
    tracker_ = std::make_unique<LongHorizonTracker>(params, gates, nominal);
  }
  bool setGateCorners(int slot, const Corners& c, double uncertainty) override {
    return tracker_->setGateCorners(slot, c, uncertainty);
  }
  bool updateState(const VehicleState& s) override { return tracker_->updateState(s); }
  bool haveState() const override { return tracker_->haveState(); }
  bool finished() const override { return tracker_->finished(); }
  int nextGate() const override { return tracker_->nextGate(); }
  bool plan() override { return tracker_->plan(); }
  const Trajectory& trajectory() const override { return tracker_->trajectory(); }
  std::vector<Eigen::Vector3d> waypoints() const override { return tracker_->waypoints(); }
  bool withinLimits() const override { return tracker_->withinLimits(); }
  bool setDragCoefficient(double c) override { return tracker_->setDragCoefficient(c); }

 private:
  std::unique_ptr<LongHorizonTracker> tracker_;
};

// A controller plugin as the controller stage's control law (the stage checks its inputs, clamps its commands
// and turns its exceptions into a hover).
class PluginController : public Controller {
 public:
  PluginController(boost::shared_ptr<drone_racing::ControllerPlugin> plugin, std::string type, const ControlLimits& l)
      : plugin_(std::move(plugin)), type_(std::move(type)), limits_(l) {}
  RateThrustCommand compute(const VehicleState& state, const FlatReference& ref) override {
    return plugin_->compute(state, ref);
  }
  std::string name() const override { return "plugin " + type_; }
  const ControlLimits& limits() const override { return limits_; }

 private:
  boost::shared_ptr<drone_racing::ControllerPlugin> plugin_;
  std::string type_;
  ControlLimits limits_;
};

// The plugin `type` ("pkg/Class") of base B from pluginlib (loader must outlive it); a type that is not
// declared, or a library that does not load, throws ConfigError naming the parameter, the type and the
// declared ones.
template <class B>
boost::shared_ptr<B> loadPlugin(pluginlib::ClassLoader<B>& loader, const std::string& param, const std::string& type) {
  try {
    return loader.createInstance(type);
  } catch (const pluginlib::PluginlibException& e) {
    std::string known;
    for (const std::string& c : loader.getDeclaredClasses()) known += (known.empty() ? "" : ", ") + c;
    throw ConfigError(param + ": value '" + type + "': " + e.what() + " (declared: " + known + ")");
  }
}

// The node's ~plugin from pluginlib (base class `base`, e.g. "drone_racing::ShortHorizonPlugin"; *loader is
// created here and must outlive the plugin), or the built-in D when ~plugin is empty.
template <class B, class D>
boost::shared_ptr<B> pluginOrBuiltin(ros::NodeHandle& pnh, const std::string& base,
                                     std::unique_ptr<pluginlib::ClassLoader<B>>* loader) {
  const std::string type = pnh.param<std::string>("plugin", "");
  if (type.empty()) return boost::make_shared<D>();
  *loader = std::make_unique<pluginlib::ClassLoader<B>>("drone_racing", base);
  ROS_INFO("%s: plugin %s", pnh.getNamespace().c_str(), type.c_str());
  return loadPlugin(**loader, pnh.resolveName("plugin"), type);
}

}  // namespace dr
