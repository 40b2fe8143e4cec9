// controller_node: odometry + flat reference in, rate + thrust out (thesis chapter 4).
// Event-driven: one command per odometry message, stamped with the odometry's stamp
// (so the simulator's lockstep mode works).
//
// Subscribes  /drone_racing/odometry  (nav_msgs/Odometry: pose and linear twist in world,
//                                      angular twist in body)
//             /drone_racing/reference (drone_racing/FlatReference)
// Publishes   /uav/input/rateThrust   (drone_racing/RateThrust)
// Service     ~reload (std_srvs/Empty): re-reads ~controller and the ~config file (gains at run time);
//             a bad file is reported and the running controller is kept.
// Private parameters:
//   controller    small_angle | geometric
//   config        path of config/controller.yaml (gains, limits)
//   vehicle       path of config/vehicle/flightgoggles.yaml (mass, gravity, thrust range, drag)
//   timeout       s, default 0.05: a state or reference older than this -> fail safe (watchdog)
//   lockstep      bool, default false: lockstep pacing (common/lockstep.h): one command per control tick,
//                 after that tick's odometry and reference, even when one of them is silent
//   arm_duration  s, default 0.2: for this long after the first odometry the thrust is raised to the
//                 vehicle's min_arming_thrust (FlightGoggles arms on the first command >= 9.9 N,
//                 more than the hover thrust); 0 disables.
// Fail safe (watchdog, control/failsafe.h, section failsafe of the config file): no reference yet ->
// hold the position (and yaw) of the first state received; the state silent, stale or not finite for
// ~timeout -> level hover by dead reckoning, then a controlled descent; the reference silent -> hold the
// position where it stopped, then descend. An ERROR names the silent input (and /diagnostics says it);
// in realtime pacing /clock drives the watchdog when odometry stops. Never publishes NaN.
#include <pluginlib/class_list_macros.hpp>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <drone_racing/ControllerConfig.h>
#include <rosgraph_msgs/Clock.h>
#include <dynamic_reconfigure/server.h>
#include <std_srvs/Empty.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <limits>
#include <memory>
#include <string>

#include "common/builtin_plugins.h"
#include "common/lockstep.h"
#include "common/node_main.h"
#include "common/ros_common.h"
#include "control/controller.h"
#include "control/failsafe.h"
#include "control/limits.h"

namespace dr {

class ControllerNode {
 public:
  ControllerNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& name) : pnh_(pnh) {
    vehicle_ = std::make_unique<YamlFile>(loadConfigParam(pnh_, "vehicle"));
    pnh_.param("timeout", timeout_, 0.05);
    pnh_.param("arm_duration", arm_duration_, 0.2);
    // One command per `decimation`-th odometry message: the simulator's lockstep waits for a command
    // at every control period of `decimation` physics steps (stamps on the step grid of integration.dt).
    pnh_.param("decimation", decimation_, 1);
    dt_ = vehicle_->child("integration").getDouble("dt", 1e-5, 0.1);
    if (decimation_ < 1 || decimation_ > 96)
      throw ConfigError("~decimation: value " + std::to_string(decimation_) + " outside [1, 96]");
    if (!(timeout_ > 0.0) || !(arm_duration_ >= 0.0))
      throw ConfigError("~timeout must be > 0 and ~arm_duration >= 0 (got " + std::to_string(timeout_) +
                        ", " + std::to_string(arm_duration_) + ")");
    std::string error;
    if (!load(&error)) throw ConfigError(error);
    lockstep_ = std::make_unique<Lockstep>(nh, pnh_.param("lockstep", false),
                                           std::vector<std::string>{"sim_bridge", "state_estimator",
                                                                    "short_horizon_planner"}, 1.0, name);
    cmd_out_ = lockstep_->advertise<drone_racing::RateThrust>("/uav/input/rateThrust", 10);
    odom_sub_ = lockstep_->subscribe<nav_msgs::Odometry>("/drone_racing/odometry", "state_estimator",
                                                         [this](const nav_msgs::Odometry& m) { onOdometry(m); }, 10);
    ref_sub_ = lockstep_->subscribe<drone_racing::FlatReference>(
        "/drone_racing/reference", "short_horizon_planner",
        [this](const drone_racing::FlatReference& m) { onReference(m); }, 10);
    if (lockstep_->enabled())
      lockstep_->setTickHandler([this](const ros::Time& t) { serveTick(t); });
    else
      clock_sub_ = nh.subscribe("/clock", 10, &ControllerNode::onClock, this, ros::TransportHints().tcpNoDelay());
    diag_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
    diag_timer_ = nh.createWallTimer(ros::WallDuration(0.1), &ControllerNode::publishDiagnostics, this);
    reload_srv_ = pnh_.advertiseService("reload", &ControllerNode::onReload, this);
    // Run-time gains (cfg/Controller.cfg): the server starts from the file's values.
    dyn_ = std::make_unique<dynamic_reconfigure::Server<drone_racing::ControllerConfig>>(dyn_mutex_, pnh_);
    dyn_->updateConfig(configFromFile());
    dyn_->setCallback([this](drone_racing::ControllerConfig& c, uint32_t) { onReconfigure(c); });
    ROS_INFO("controller_node: %s controller, thrust [%.2f, %.2f] N, tilt <= %.0f deg, timeout %.3f s",
             controller_->name().c_str(), limits_.min_thrust, limits_.max_thrust,
             limits_.max_tilt * 180.0 / M_PI, timeout_);
  }

 private:
  // (Re)loads ~controller and ~config; on failure keeps the current controller.
  bool load(std::string* error) {
    std::string kind, config;
    if (!pnh_.getParam("controller", kind) || !pnh_.getParam("config", config)) {
      *error = "private parameters ~controller and ~config are required";
      return false;
    }
    try {
      const YamlFile yaml = YamlFile::load(config);
      ControlLimits limits = ControlLimits::fromYaml(*vehicle_, yaml);
      // ~plugin (pkg/Type, drone_racing/plugins.h): a controller from pluginlib instead of ~controller's.
      const std::string plugin = pnh_.param<std::string>("plugin", "");
      std::unique_ptr<Controller> c;
      if (plugin.empty()) {
        c = makeController(kind, yaml, limits);
      } else {
        if (!plugin_loader_)
          plugin_loader_ = std::make_unique<pluginlib::ClassLoader<drone_racing::ControllerPlugin>>(
              "drone_racing", "drone_racing::ControllerPlugin");
        auto p = loadPlugin(*plugin_loader_, pnh_.resolveName("plugin"), plugin);
        p->initialize(pnh_, limits);
        c = std::make_unique<PluginController>(p, plugin, limits);
      }
      plugin_ = plugin;
      failsafe_params_ = FailSafeParams::fromYaml(yaml);
      failsafe_ = std::make_unique<FailSafe>(failsafe_params_, limits);
      limits_ = limits;
      controller_ = std::move(c);
      kind_ = kind;
      config_path_ = config;
      return true;
    } catch (const std::exception& e) {
      *error = e.what();
      return false;
    }
  }

  // Gain names of the active controller's section of config/controller.yaml.
  struct GainKeys {
    const char *kp, *kv, *katt;
  };
  GainKeys keys() const {
    return kind_ == "small_angle" ? GainKeys{"kp", "kd", "k_attitude"} : GainKeys{"kp", "kv", "k_r"};
  }

  drone_racing::ControllerConfig configFromFile() const {
    drone_racing::ControllerConfig c;
    const YamlFile y = YamlFile::load(config_path_).child(kind_);
    const GainKeys k = keys();
    const Eigen::Vector3d kp = y.getVector3(k.kp), kv = y.getVector3(k.kv), ka = y.getVector3(k.katt);
    c.kp_xy = kp.x();
    c.kp_z = kp.z();
    c.kv_xy = kv.x();
    c.kv_z = kv.z();
    c.katt_xy = ka.x();
    c.katt_z = ka.z();
    c.feedforward = y.getBool("feedforward");
    c.drag_feedforward = y.getBool("drag_feedforward");
    c.inner_loop_boost = y.getDouble("inner_loop_boost", 1.0, 10.0);
    return c;
  }

  // A new controller from the file with the reconfigured gains; validated like the file.
  void onReconfigure(const drone_racing::ControllerConfig& c) {
    if (!plugin_.empty()) return;  // a plugin's gains are its own (its ~parameters); reload re-initialises it
    try {
      YAML::Node root = YAML::Clone(YAML::LoadFile(config_path_));
      YAML::Node sec = root[kind_];
      const GainKeys k = keys();
      sec[k.kp] = std::vector<double>{c.kp_xy, c.kp_xy, c.kp_z};
      sec[k.kv] = std::vector<double>{c.kv_xy, c.kv_xy, c.kv_z};
      sec[k.katt] = std::vector<double>{c.katt_xy, c.katt_xy, c.katt_z};
      sec["feedforward"] = static_cast<bool>(c.feedforward);
      sec["drag_feedforward"] = static_cast<bool>(c.drag_feedforward);
      sec["inner_loop_boost"] = c.inner_loop_boost;
      const YamlFile yaml(root, config_path_ + " (dynamic_reconfigure)", "");
      ControlLimits limits = ControlLimits::fromYaml(*vehicle_, yaml);
      auto next = makeController(kind_, yaml, limits);
      limits_ = limits;
      controller_ = std::move(next);
      ROS_INFO("controller_node: gains kp (%.2f, %.2f) kv (%.2f, %.2f) katt (%.2f, %.2f) ff %d drag %d boost %.2f",
               c.kp_xy, c.kp_z, c.kv_xy, c.kv_z, c.katt_xy, c.katt_z, c.feedforward, c.drag_feedforward,
               c.inner_loop_boost);
    } catch (const std::exception& e) {
      ROS_ERROR("controller_node: reconfigure rejected, keeping the running controller: %s", e.what());
    }
  }

  bool onReload(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
    std::string error;
    if (!load(&error)) {
      ROS_ERROR("controller_node: reload failed, keeping the running controller: %s", error.c_str());
      return false;
    }
    ROS_INFO("controller_node: reloaded, %s controller", controller_->name().c_str());
    if (dyn_) dyn_->updateConfig(configFromFile());
    return true;
  }

  // Realtime: the short-horizon planner answers each control tick's odometry with a reference of the
  // same stamp. A state whose reference has not arrived yet waits for it (so the command for a tick uses
  // that tick's reference), until the next state comes: then it is served with the newest reference.
  // Lockstep: inputs are only stored; serveTick() answers the tick once both have been handed over.
  void onReference(const drone_racing::FlatReference& m) {
    ref_ = fromMsg(m);
    have_ref_ = true;
    if (lockstep_->enabled()) return;
    if (pending_ && ref_.t >= pending_->header.stamp.toSec() - 1e-6) {
      const nav_msgs::Odometry o = *pending_;
      pending_.reset();
      serve(o);
    }
  }

  bool onGrid(double t) const {
    return decimation_ <= 1 || !std::isfinite(t) || std::llround(t / dt_) % decimation_ == 0;
  }

  void onOdometry(const nav_msgs::Odometry& m) {
    const VehicleState s = fromMsg(m);
    if (!onGrid(s.t)) return;
    if (lockstep_->enabled()) {
      latest_ = m;
      return;
    }
    if (pending_) {
      const nav_msgs::Odometry o = *pending_;
      pending_.reset();
      serve(o);
    }
    if (have_ref_ && isValid(s) && ref_.t < s.t - 1e-6 && ref_sub_.getNumPublishers() > 0) {
      pending_ = m;
      return;
    }
    serve(m);
  }

  void serve(const nav_msgs::Odometry& m) {
    const VehicleState s = fromMsg(m);
    const double now = ros::Time::now().toSec();
    publishCommand(decide(std::isfinite(s.t) ? s.t : now, now, &s), m.header.stamp);
  }

  // Lockstep: the command for tick t, from the newest odometry (the tick's, unless the estimator is silent).
  void serveTick(const ros::Time& t) {
    const VehicleState s = latest_ ? fromMsg(*latest_) : VehicleState();
    publishCommand(decide(t.toSec(), t.toSec(), latest_ ? &s : nullptr), t);
  }

  // Realtime watchdog: odometry stopped, /clock goes on: answer the control ticks with the fail-safe.
  void onClock(const rosgraph_msgs::Clock& m) {
    const double t = m.clock.toSec();
    // Silent in sim time and in wall time (a clock that jumps ahead of a state about to arrive is not silence).
    if (!have_state_ || !onGrid(t) || t - last_state_t_ <= timeout_ ||
        (ros::WallTime::now() - last_state_wall_).toSec() <= timeout_)
      return;
    publishCommand(decide(t, t, nullptr), m.clock);
  }

  void publishCommand(RateThrustCommand cmd, const ros::Time& stamp) {
    cmd.t = stamp.toSec();
    if (!isValid(cmd)) cmd = hoverCommand(limits_, stamp.toSec());
    drone_racing::RateThrust out = toMsg(cmd);
    out.header.stamp = stamp;  // exactly the tick's (odometry's) stamp
    lockstep_->publish(cmd_out_, out);
    if (!lockstep_->enabled()) lockstep_->tickDone(stamp);
  }

  // The command at time t for state *s (nullptr: none), judged at `now`. The watchdog lives here.
  RateThrustCommand decide(double t, double now, const VehicleState* s) {
    const bool state_ok = s && isValid(*s) && !(now > 0.0 && now - s->t > timeout_);
    if (!state_ok) {
      if (!have_state_) return hoverCommand(limits_, t);  // nothing known yet: level hover at rest
      if (!failsafe_->blindActive())
        ROS_ERROR("controller_node: no state on /drone_racing/odometry since t = %.3f s (%s): fail safe, level "
                  "hover by dead reckoning, then a descent at %.2f m/s",
                  last_state_t_, s && !isValid(*s) ? "not finite" : "silent", failsafe_params_.descent_speed);
      DR_ERROR_THROTTLE(1.0, "controller_node: still no state on /drone_racing/odometry (last at %.3f s, now %.3f s)",
                        last_state_t_, now);
      status_ = "no state on /drone_racing/odometry since " + std::to_string(last_state_t_) + " s";
      return failsafe_->blind(t, last_good_);
    }
    if (failsafe_->blindActive()) {
      ROS_WARN("controller_node: state back on /drone_racing/odometry at t = %.3f s", s->t);
      failsafe_->reset();
    }
    have_state_ = true;
    last_state_t_ = s->t;
    last_state_wall_ = ros::WallTime::now();
    last_good_ = *s;
    if (std::isnan(first_t_)) first_t_ = s->t;
    RateThrustCommand cmd;
    if (!have_ref_) {
      if (!have_hold_) {
        hold_ = holdReference(*s);
        have_hold_ = true;
        ROS_INFO("controller_node: no reference yet, holding (%.2f, %.2f, %.2f)", hold_.p.x(), hold_.p.y(),
                 hold_.p.z());
      }
      cmd = controller_->compute(*s, hold_);
    } else if (!isValid(ref_) || s->t - ref_.t > timeout_) {
      if (!failsafe_->holdActive())
        ROS_ERROR("controller_node: no reference on /drone_racing/reference since t = %.3f s (%s): fail safe, "
                  "holding (%.2f, %.2f, %.2f), then a descent at %.2f m/s",
                  ref_.t, isValid(ref_) ? "silent" : "not finite", s->p.x(), s->p.y(), s->p.z(),
                  failsafe_params_.descent_speed);
      status_ = "no reference on /drone_racing/reference since " + std::to_string(ref_.t) + " s";
      cmd = controller_->compute(*s, failsafe_->hold(t, *s));
      return cmd;
    } else {
      if (failsafe_->holdActive()) {
        ROS_WARN("controller_node: reference back on /drone_racing/reference at t = %.3f s", ref_.t);
        failsafe_->reset();
      }
      cmd = controller_->compute(*s, ref_);
    }
    status_.clear();
    cmd.thrust = armingThrust(cmd.thrust, s->t - first_t_, arm_duration_, limits_);
    return cmd;
  }

  void publishDiagnostics(const ros::WallTimerEvent&) {
    diagnostic_msgs::DiagnosticArray arr;
    arr.header.stamp = ros::Time::now();
    diagnostic_msgs::DiagnosticStatus st;
    st.name = "controller: watchdog";
    st.hardware_id = "uav";
    st.level = status_.empty() ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::ERROR;
    st.message = status_.empty() ? (have_state_ ? "tracking" : "waiting for the first state") : "fail safe: " + status_;
    for (const std::string& n : lockstep_->lost()) {
      diagnostic_msgs::KeyValue kv;
      kv.key = "lockstep: lost";
      kv.value = n;
      st.values.push_back(kv);
    }
    arr.status.push_back(st);
    diag_pub_.publish(arr);
  }

  ros::NodeHandle pnh_;
  std::unique_ptr<YamlFile> vehicle_;
  ControlLimits limits_;
  std::unique_ptr<pluginlib::ClassLoader<drone_racing::ControllerPlugin>> plugin_loader_;  // outlives controller_
  std::string plugin_;
  std::unique_ptr<Controller> controller_;
  double timeout_ = 0.05, arm_duration_ = 0.2, dt_ = 1.0 / 960.0;
  int decimation_ = 1;
  std::optional<nav_msgs::Odometry> pending_, latest_;
  std::unique_ptr<Lockstep> lockstep_;
  int cmd_out_ = 0;
  std::unique_ptr<FailSafe> failsafe_;
  FailSafeParams failsafe_params_;
  VehicleState last_good_;
  double last_state_t_ = 0.0;
  ros::WallTime last_state_wall_;
  bool have_state_ = false;
  std::string status_;
  ros::Subscriber clock_sub_;
  ros::Publisher diag_pub_;
  ros::WallTimer diag_timer_;
  double first_t_ = std::numeric_limits<double>::quiet_NaN();
  FlatReference ref_, hold_;
  bool have_ref_ = false, have_hold_ = false;
  ros::Subscriber odom_sub_, ref_sub_;
  ros::ServiceServer reload_srv_;
  std::string kind_, config_path_;
  boost::recursive_mutex dyn_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<drone_racing::ControllerConfig>> dyn_;
};

}  // namespace dr

namespace dr {
using ControllerNodelet = NodeletOf<ControllerNode>;
int controllerMain(int argc, char** argv) { return runNode<ControllerNode>(argc, argv, "controller"); }
}  // namespace dr
PLUGINLIB_EXPORT_CLASS(dr::ControllerNodelet, nodelet::Nodelet)
