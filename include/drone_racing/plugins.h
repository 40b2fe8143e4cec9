// Bring your own controller or planner: the base classes that pluginlib loads from any catkin package.
//
//   roslaunch drone_racing race.launch controller_plugin:=my_pkg/MyController
//   roslaunch drone_racing race.launch short_horizon_plugin:=my_pkg/MyShortHorizon long_horizon_plugin:=my_pkg/MyLongHorizon
//
// A plugin is a class with a default constructor deriving from one of these, exported with
// PLUGINLIB_EXPORT_CLASS(my_pkg::MyController, drone_racing::ControllerPlugin) and listed in the package's
// plugin description file (<export><drone_racing plugin="${prefix}/plugins.xml"/></export> in its
// package.xml). examples/example_controller is one, with its rostest. The built-in ones are registered the
// same way (drone_racing's plugins.xml): drone_racing/GeometricController, drone_racing/SmallAngleController,
// drone_racing/MinSnapShortHorizon, drone_racing/MinAccelerationLongHorizon.
//
// The node around a plugin keeps its duties: the lockstep chain, message checks (a NaN state or reference
// never reaches the plugin), the controller's watchdog and fail-safe, the arming thrust, and the clamp of
// every command to the vehicle's limits (a non-finite command becomes a level hover). Times are sim time
// in seconds, positions in the world frame (z up), the state's angular rate in the body frame.
// initialize() may throw std::exception: the node reports the message and refuses to start.
#pragma once
#include <ros/node_handle.h>

#include <array>
#include <string>
#include <vector>

#include "common/types.h"
#include "control/limits.h"
#include "planning/long_horizon.h"
#include "planning/short_horizon.h"

namespace drone_racing {

// State + flat reference -> body rates + collective thrust (FlightGoggles' rate-thrust input).
class ControllerPlugin {
 public:
  virtual ~ControllerPlugin() = default;
  // pnh: the controller node's private handle (~config: config/controller.yaml, ~vehicle, your own keys);
  // limits: the vehicle's mass, gravity, drag and the thrust / tilt / rate limits of ~config.
  virtual void initialize(ros::NodeHandle& pnh, const dr::ControlLimits& limits) = 0;
  virtual dr::RateThrustCommand compute(const dr::VehicleState& state, const dr::FlatReference& ref) = 0;
};

// Long trajectory + drone state -> the short trajectory the reference is sampled from (at the state's time):
// dr::ShortHorizon's update() (planning/short_horizon.h), with this initialize().
class ShortHorizonPlugin : public dr::ShortHorizon {
 public:
  // pnh: the short-horizon node's private handle; params: the planner profile (~profile).
  virtual void initialize(ros::NodeHandle& pnh, const dr::PlannerParams& params) = 0;
};

// Gates + drone state -> the long trajectory through the remaining gates: dr::LongHorizon's methods
// (planning/long_horizon.h: setGateCorners, updateState, haveState, finished, nextGate, plan, trajectory, and
// optionally waypoints, withinLimits), with this initialize().
class LongHorizonPlugin : public dr::LongHorizon {
 public:
  // The race's gates in order (a gate flown twice appears twice), their nominal corners.
  virtual void initialize(ros::NodeHandle& pnh, const dr::PlannerParams& params, const std::vector<std::string>& gates,
                          const std::vector<Corners>& nominal) = 0;
};

}  // namespace drone_racing
