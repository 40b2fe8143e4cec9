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
//   config        path of config/controller.yaml (gains, limits, the watchdog's timeout and fail-safe, arming)
//   vehicle       path of config/vehicle/flightgoggles.yaml (mass, gravity, thrust range, drag)
//   lockstep      bool, default false: lockstep pacing (common/lockstep.h): one command per control tick,
//                 after that tick's odometry and reference, even when one of them is silent
//   decimation    int, default 1: one command per decimation-th odometry message (the control period in steps)
//   plugin        pkg/Type of a drone_racing::ControllerPlugin instead of ~controller's law
// The rules of a command (hold, fail-safe, arming, clamp: race/controller_stage.h) are the stage's; this node
// logs its transitions (an ERROR names the silent input, /diagnostics says it). In realtime pacing /clock drives
// the watchdog when odometry stops. Never publishes NaN.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <drone_racing/ControllerConfig.h>
#include <rosgraph_msgs/Clock.h>
#include <dynamic_reconfigure/server.h>
#include <std_srvs/Empty.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "common/builtin_plugins.h"
#include "common/lockstep.h"
#include "common/node_main.h"
#include "common/ros_common.h"
#include "race/controller_stage.h"

namespace dr {

class ControllerNode {
 public:
  ControllerNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& name) : pnh_(pnh) {
    vehicle_ = std::make_unique<YamlFile>(loadConfigParam(pnh_, "vehicle", ConfigKind::Vehicle));
    // One command per `decimation`-th odometry message: the simulator's lockstep waits for a command
    // at every control period of `decimation` physics steps (stamps on the step grid of integration.dt).
    decimation_ = decimationParam(pnh_, 1);
    dt_ = vehicle_->child("integration").getDouble("dt", 1e-5, 0.1);
    load();
    lockstep_ = std::make_unique<Lockstep>(nh, pnh_.param("lockstep", false),
                                           std::vector<std::string>{"sim_bridge", "state_estimator",
                                                                    "short_horizon_planner"}, 1.0, name);
    cmd_out_ = lockstep_->advertise<drone_racing::RateThrust>("/uav/input/rateThrust", 10);
    lockstep_->subscribe("/drone_racing/odometry", "state_estimator", &ControllerNode::onOdometry, this, 10);
    ref_sub_ = lockstep_->subscribe("/drone_racing/reference", "short_horizon_planner", &ControllerNode::onReference,
                                    this, 10);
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
    const ControlLimits& l = stage_->limits();
    ROS_INFO("controller_node: %s controller, thrust [%.2f, %.2f] N, tilt <= %.0f deg, timeout %.3f s",
             stage_->controller().name().c_str(), l.min_thrust, l.max_thrust, l.max_tilt * 180.0 / M_PI,
             stage_->params().timeout);
  }

 private:
  // (Re)loads ~controller and ~config; throws (keeping the current controller) on a bad one.
  void load() {
    std::string kind, config;
    if (!pnh_.getParam("controller", kind) || !pnh_.getParam("config", config))
      throw ConfigError("private parameters ~controller and ~config are required");
    const YamlFile yaml = loadConfig(config, ConfigKind::Controller, vehicle_->file());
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
    const ControllerStageParams params = ControllerStageParams::fromYaml(yaml);
    plugin_ = plugin;
    if (stage_)
      stage_->replace(std::move(c), params);
    else
      stage_ = std::make_unique<ControllerStage>(std::move(c), params);
    kind_ = kind;
    config_path_ = config;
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
      stage_->replace(makeController(kind_, yaml, limits), ControllerStageParams::fromYaml(yaml));
      ROS_INFO("controller_node: gains kp (%.2f, %.2f) kv (%.2f, %.2f) katt (%.2f, %.2f) ff %d drag %d boost %.2f",
               c.kp_xy, c.kp_z, c.kv_xy, c.kv_z, c.katt_xy, c.katt_z, c.feedforward, c.drag_feedforward,
               c.inner_loop_boost);
    } catch (const std::exception& e) {
      ROS_ERROR("controller_node: reconfigure rejected, keeping the running controller: %s", e.what());
    }
  }

  bool onReload(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
    try {
      load();
    } catch (const std::exception& e) {
      ROS_ERROR("controller_node: reload failed, keeping the running controller: %s", e.what());
      return false;
    }
    ROS_INFO("controller_node: reloaded, %s controller", stage_->controller().name().c_str());
    if (dyn_) dyn_->updateConfig(configFromFile());
    return true;
  }

  // Realtime: the short-horizon planner answers each control tick's odometry with a reference of the
  // same stamp. A state whose reference has not arrived yet waits for it (so the command for a tick uses
  // that tick's reference), until the next state comes: then it is served with the newest reference.
  // Lockstep: inputs are only stored; serveTick() answers the tick once both have been handed over.
  void onReference(const drone_racing::FlatReference& m) {
    stage_->reference(fromMsg(m));
    have_ref_ = true;
    if (lockstep_->enabled()) return;
    if (pending_ && stage_->lastReference().t >= pending_->header.stamp.toSec() - 1e-6)
      serve(*std::exchange(pending_, std::nullopt));
  }

  bool onGrid(double t) const { return onControlGrid(t, dt_, decimation_); }

  void onOdometry(const nav_msgs::Odometry& m) {
    const VehicleState s = fromMsg(m);
    if (!onGrid(s.t)) return;
    if (lockstep_->enabled()) {
      latest_ = m;
      return;
    }
    if (pending_) serve(*std::exchange(pending_, std::nullopt));
    if (have_ref_ && isValid(s) && stage_->lastReference().t < s.t - 1e-6 && ref_sub_.getNumPublishers() > 0) {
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
    const double timeout = stage_->params().timeout;
    if (stage_->mode() == ControllerStage::Mode::Waiting || !onGrid(t) || t - stage_->lastStateTime() <= timeout ||
        (ros::WallTime::now() - last_state_wall_).toSec() <= timeout)
      return;
    publishCommand(decide(t, t, nullptr), m.clock);
  }

  void publishCommand(RateThrustCommand cmd, const ros::Time& stamp) {
    cmd.t = stamp.toSec();
    drone_racing::RateThrust out = toMsg(cmd);
    out.header.stamp = stamp;  // exactly the tick's (odometry's) stamp
    lockstep_->publish(cmd_out_, out);
    if (!lockstep_->enabled()) lockstep_->tickDone(stamp);
  }

  // The stage's command at time t for state *s (nullptr: none), judged at `now`; its transitions logged.
  RateThrustCommand decide(double t, double now, const VehicleState* s) {
    using Mode = ControllerStage::Mode;
    const Mode before = stage_->mode();
    const RateThrustCommand cmd = stage_->command(t, now, s);
    const Mode m = stage_->mode();
    const double last = stage_->lastStateTime(), descent = stage_->params().failsafe.descent_speed;
    if (m == Mode::StateLost) {
      if (before != Mode::StateLost)
        ROS_ERROR("controller_node: no state on /drone_racing/odometry since t = %.3f s (%s): fail safe, level "
                  "hover by dead reckoning, then a descent at %.2f m/s", last, stage_->stateProblem(), descent);
      DR_ERROR_THROTTLE(1.0, "controller_node: still no state on /drone_racing/odometry (last at %.3f s, now %.3f s)",
                        last, now);
      status_ = "no state on /drone_racing/odometry since " + std::to_string(last) + " s";
      return cmd;
    }
    if (m != Mode::Waiting) last_state_wall_ = ros::WallTime::now();
    if (before == Mode::StateLost) ROS_WARN("controller_node: state back on /drone_racing/odometry at t = %.3f s", last);
    const FlatReference& ref = stage_->lastReference();
    if (m == Mode::Holding && before != Mode::Holding)
      ROS_INFO("controller_node: no reference yet, holding (%.2f, %.2f, %.2f)", stage_->holdReference().p.x(),
               stage_->holdReference().p.y(), stage_->holdReference().p.z());
    if (m == Mode::ReferenceLost && before != Mode::ReferenceLost)
      ROS_ERROR("controller_node: no reference on /drone_racing/reference since t = %.3f s (%s): fail safe, "
                "holding (%.2f, %.2f, %.2f), then a descent at %.2f m/s", ref.t, isValid(ref) ? "silent" : "not finite",
                s->p.x(), s->p.y(), s->p.z(), descent);
    if (before == Mode::ReferenceLost && m == Mode::Tracking)
      ROS_WARN("controller_node: reference back on /drone_racing/reference at t = %.3f s", ref.t);
    if (!stage_->error().empty())
      DR_ERROR_THROTTLE(1.0, "controller plugin %s: %s: level hover", plugin_.c_str(), stage_->error().c_str());
    status_ = m == Mode::ReferenceLost ? "no reference on /drone_racing/reference since " + std::to_string(ref.t) + " s" : "";
    return cmd;
  }

  void publishDiagnostics(const ros::WallTimerEvent&) {
    diagnostic_msgs::DiagnosticArray arr;
    arr.header.stamp = ros::Time::now();
    std::vector<std::pair<std::string, std::string>> lost;
    for (const std::string& n : lockstep_->lost()) lost.emplace_back("lockstep: lost", n);
    using S = diagnostic_msgs::DiagnosticStatus;
    const bool waiting = stage_->mode() == ControllerStage::Mode::Waiting;
    arr.status.push_back(diagnosticStatus(
        "controller: watchdog", status_.empty() ? S::OK : S::ERROR,
        status_.empty() ? (waiting ? "waiting for the first state" : "tracking") : "fail safe: " + status_, lost));
    diag_pub_.publish(arr);
  }

  ros::NodeHandle pnh_;
  std::unique_ptr<YamlFile> vehicle_;
  std::unique_ptr<pluginlib::ClassLoader<drone_racing::ControllerPlugin>> plugin_loader_;  // outlives stage_
  std::string plugin_;
  std::unique_ptr<ControllerStage> stage_;
  double dt_ = 1.0 / 960.0;
  int decimation_ = 1;
  std::optional<nav_msgs::Odometry> pending_, latest_;
  std::unique_ptr<Lockstep> lockstep_;
  int cmd_out_ = 0;
  ros::WallTime last_state_wall_;
  std::string status_;
  ros::Subscriber clock_sub_;
  ros::Publisher diag_pub_;
  ros::WallTimer diag_timer_;
  bool have_ref_ = false;
  ros::Subscriber ref_sub_;
  ros::ServiceServer reload_srv_;
  std::string kind_, config_path_;
  boost::recursive_mutex dyn_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<drone_racing::ControllerConfig>> dyn_;
};

}  // namespace dr

DR_NODE(ControllerNode, ControllerNodelet, controller)
