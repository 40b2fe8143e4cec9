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
#include "planning/planner_params.h"
#include "planning/trajectory.h"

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

// Long trajectory + drone state -> the short trajectory the reference is sampled from (at the state's time).
class ShortHorizonPlugin {
 public:
  virtual ~ShortHorizonPlugin() = default;
  // pnh: the short-horizon node's private handle; params: the planner profile (~config).
  virtual void initialize(ros::NodeHandle& pnh, const dr::PlannerParams& params) = 0;
  // *out must start at state.t. false: keep the last short trajectory (out untouched).
  virtual bool update(const dr::Trajectory& long_traj, const dr::VehicleState& state, dr::Trajectory* out) = 0;
};

// Gates + drone state -> the long trajectory through the remaining gates.
class LongHorizonPlugin {
 public:
  using Corners = std::array<Eigen::Vector3d, 4>;
  virtual ~LongHorizonPlugin() = default;
  // The race's gates in order (a gate flown twice appears twice), their nominal corners.
  virtual void initialize(ros::NodeHandle& pnh, const dr::PlannerParams& params, const std::vector<std::string>& gates,
                          const std::vector<Corners>& nominal) = 0;
  // A gate estimate for race slot `slot` (uncertainty: m, the estimate's 1-sigma); false: rejected.
  virtual bool setGateCorners(int slot, const Corners& corners, double uncertainty) = 0;
  // The drone's state; true when it passed a gate (a re-plan is due).
  virtual bool updateState(const dr::VehicleState& state) = 0;
  virtual bool haveState() const = 0;
  virtual bool finished() const = 0;  // every gate passed
  virtual int nextGate() const = 0;   // race slot of the next gate
  // Re-plans from the last state through the remaining gates; false: keep the last trajectory.
  virtual bool plan() = 0;
  virtual const dr::Trajectory& trajectory() const = 0;
  // Optional, for rviz and warnings: the last plan's waypoints, and whether its timing met the limits.
  virtual std::vector<Eigen::Vector3d> waypoints() const { return {}; }
  virtual bool withinLimits() const { return true; }
};

}  // namespace drone_racing
