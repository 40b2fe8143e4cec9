// state_estimator_node: IMU + pose in, odometry out. A thin shell around the estimator stage
// (race/estimator_stage.h, dr::StateEstimator), which says when an odometry is due.
//
// Subscribes  /uav/sensors/imu              (sensor_msgs/Imu, 960 Hz once armed)
//             mode pose_differencing: /uav/ground_truth/odometry (nav_msgs/Odometry, only its pose),
//                                     or tf world -> uav/imu with ~pose_source tf
//             mode ekf:               /uav/sensors/pose (geometry_msgs/PoseWithCovarianceStamped,
//                                     the simulator's noisy delayed pose sensor)
//             mode vio:               /uav/camera/left/ir_beacons (drone_racing/IRMarkerArray) and
//                                     /uav/sensors/downward_laser_rangefinder (sensor_msgs/Range); no
//                                     ground truth, no pose sensor, no tf. The gate map, its perturbation
//                                     bounds and the start pose come from the simulator's rosparams.
// Publishes   /drone_racing/odometry (nav_msgs/Odometry): one per IMU message, stamped with it,
//             pose and linear twist in world, angular twist in body, with covariances. Before the
//             first IMU message (FlightGoggles sends IMU only once armed) one per lockstep tick or /clock
//             tick (ekf, vio: from the start pose at rest), or per pose message (pose_differencing).
//             When inputs stop (stale_timeout) nothing is published and a throttled ERROR says why.
//             mode vio: /drone_racing/vio/gates (drone_racing/GateEstimateArray): every gate of the map as
//             the filter estimates it, one per beacon message (gate_perception ~source vio relays them).
//             A diverged filter stops the odometry (the controller's fail-safe) and says so on /diagnostics.
// Private parameters:
//   mode         pose_differencing | ekf (overrides the config file's)
//   config       path of config/estimator.yaml
//   vehicle      path of config/vehicle/flightgoggles.yaml (IMU noise, process noise, gravity)
//   pose_source  odometry (default) | tf   (mode pose_differencing)
//   lockstep     bool (default false): lockstep pacing (common/lockstep.h); odometry at every control
//                tick, from the inputs the simulator sent up to it, in the order it sent them
#include <diagnostic_msgs/DiagnosticArray.h>
#include <drone_racing/GateEstimateArray.h>
#include <sensor_msgs/Range.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Imu.h>
#include <tf2_ros/transform_listener.h>

#include <memory>

#include "common/lockstep.h"
#include "common/node_main.h"
#include "common/ros_common.h"
#include "race/estimator_stage.h"
#include "sim/simulator.h"

namespace dr {

class StateEstimatorNode {
 public:
  StateEstimatorNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& name) {
    const YamlFile config = loadConfigParam(pnh, "config", ConfigKind::Estimator);
    const YamlFile vehicle = loadConfigParam(pnh, "vehicle", ConfigKind::Vehicle);
    const std::string mode = pnh.param<std::string>("mode", "");
    const auto params = StateEstimatorParams::fromYaml(config, vehicle, mode);
    stage_ = std::make_unique<EstimatorStage>(params);
    pose_source_ = pnh.param<std::string>("pose_source", "odometry");
    if (pose_source_ != "odometry" && pose_source_ != "tf")
      throw ConfigError("~pose_source: value '" + pose_source_ + "' is not one of odometry | tf");

    lockstep_ = std::make_unique<Lockstep>(nh, pnh.param("lockstep", false), std::vector<std::string>{"sim_bridge"}, 1.0, name);
    odom_out_ = lockstep_->advertise<nav_msgs::Odometry>("/drone_racing/odometry", 100);
    diag_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
    lockstep_->subscribe("/uav/sensors/imu", "sim_bridge", &StateEstimatorNode::onImu, this, 200);
    const bool ekf = params.mode == StateEstimatorParams::Mode::Ekf;
    const bool vio = params.mode == StateEstimatorParams::Mode::Vio;
    if (vio) {
      startVio(vehicle);
      gates_out_ = lockstep_->advertise<drone_racing::GateEstimateArray>("/drone_racing/vio/gates", 10);
      lockstep_->subscribe("/uav/camera/left/ir_beacons", "sim_bridge", &StateEstimatorNode::onBeacons, this, 10);
      lockstep_->subscribe("/uav/sensors/downward_laser_rangefinder", "sim_bridge", &StateEstimatorNode::onRange, this,
                           10);
    } else if (ekf) {
      // The start pose: a pose source without the simulator's (e.g. motion capture) starts at its first pose; a
      // malformed one refuses to start (loadStartPose).
      bool have_start = true;
      try {
        waitForParam(nh, kStartPoseParam);
      } catch (const ConfigError& e) {
        have_start = false;
        ROS_WARN("state_estimator_node: %s; the EKF starts at the first pose instead (a simulator that waits for "
                 "the first command before it sends a pose, sim_bridge in realtime, then waits for ever)", e.what());
      }
      if (have_start) {
        Eigen::Vector3d p0;
        Eigen::Quaterniond q0;
        loadStartPose(nh, &p0, &q0);
        stage_->startEkf(ros::Time::now().toSec(), p0, q0);
      }
      lockstep_->subscribe("/uav/sensors/pose", "sim_bridge", &StateEstimatorNode::onPoseSensor, this, 100);
    } else if (pose_source_ == "odometry") {
      lockstep_->subscribe("/uav/ground_truth/odometry", "sim_bridge", &StateEstimatorNode::onTruth, this, 200);
    } else {
      if (lockstep_->enabled())
        ROS_WARN("state_estimator_node: pose from tf is outside the lockstep chain: the race is not repeatable");
      tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
      tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
    }
    // Before arming (FlightGoggles sends no IMU until armed, and none until the first command) odometry goes out
    // on every /clock tick (the simulator's step): vio and ekf (the pose sensor is slower than the control rate)
    // in realtime, from the start pose at rest or the last pose (lockstep: at every control tick); a pose from
    // tf is read at each IMU sample and, until the IMU starts, at each /clock tick.
    if (tf_buffer_ || ((vio || ekf) && !lockstep_->enabled()))
      clock_sub_ = nh.subscribe("/clock", 100, &StateEstimatorNode::onClock, this, ros::TransportHints().tcpNoDelay());
    // Lockstep: every control tick gets its odometry, stamped with the tick (before arming there is no IMU).
    lockstep_->setTickHandler([this](const ros::Time& t) { publish(stage_->tick(t.toSec()), t); });
    watchdog_ = nh.createTimer(ros::Duration(0.05), &StateEstimatorNode::onWatchdog, this);
    ROS_INFO("state_estimator_node: mode %s, pose from %s, stale_timeout %.3f s",
             vio ? "vio" : (ekf ? "ekf" : "pose_differencing"),
             vio ? "IMU + IR beacons + rangefinder (no ground truth)"
                 : (ekf ? "/uav/sensors/pose" : (pose_source_ == "tf" ? "tf world -> uav/imu" : "/uav/ground_truth/odometry")),
             params.stale_timeout);
  }

 private:
  void startVio(const YamlFile& vehicle) {
    ros::NodeHandle nh;
    const GateMapParams map = loadGateMapParams(nh);
    std::vector<VioEkf::MapGate> gates;
    for (size_t i = 0; i < map.names.size(); ++i) gates.push_back({map.names[i], map.corners[i], map.bounds[i]});
    stage_->startVio(CameraIntrinsics::fromYaml(vehicle.child("camera")), defaultBodyToCamera(), gates,
                     ros::Time::now().toSec(), map.start_p, map.start_q);
    range_max_ = SimParams::fromYaml(vehicle).range_max;
    int uncertain = 0;
    for (const auto& g : gates) uncertain += (g.bound.array() > 0).any() ? 1 : 0;
    ROS_INFO("state_estimator_node: vio over %zu gates (%d with a perturbation bound), start (%.2f %.2f %.2f)",
             gates.size(), uncertain, map.start_p.x(), map.start_p.y(), map.start_p.z());
  }

  void onBeacons(const drone_racing::IRMarkerArray& m) {
    stage_->markers(m.header.stamp.toSec(), markersFromMsg(m));
    const VioEkf* f = stage_->estimator().vio();
    drone_racing::GateEstimateArray arr;
    arr.header.stamp = m.header.stamp;
    arr.header.frame_id = "world";
    for (const auto& g : f->gates()) {
      drone_racing::GateEstimate& e = arr.gates.emplace_back();
      e.name = g.name;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& p : g.corners) {
        e.corners.push_back(toPoint(p));
        c += p / 4.0;
      }
      e.center = toPoint(c);
      e.accepted = g.accepted;
      e.rejected = g.rejected;
      e.uncertainty = g.std;
    }
    lockstep_->publish(gates_out_, arr);
  }

  void onRange(const sensor_msgs::Range& m) {
    const double t = m.header.stamp.toSec(), r = rangeFromFlightGoggles(m.range, range_max_);
    if (std::isnan(r) || !std::isfinite(t)) {
      drops_.drop("rangefinder message (range or stamp not a number)");
      return;
    }
    stage_->range(t, r);  // out of range, tilted or a gate bar: not used (counted on /diagnostics)
  }

  void onImu(const sensor_msgs::Imu& m) {
    if (tf_buffer_) pollTf(m.header.stamp);
    publish(stage_->imu(m.header.stamp.toSec(), toEigen(m.linear_acceleration), toEigen(m.angular_velocity)),
            m.header.stamp);
    if (stage_->dropped()) drops_.drop("IMU message (not finite or not newer)");
  }

  // Realtime, before the IMU starts (FlightGoggles sends none until armed): odometry on every /clock tick.
  void onClock(const rosgraph_msgs::Clock& m) {
    if (stage_->imuStarted()) return;
    if (tf_buffer_) pollTf();
    publish(stage_->clock(m.clock.toSec()), m.clock);
  }

  void onTruth(const nav_msgs::Odometry& m) {
    pose(m.header.stamp, toEigen(m.pose.pose.position), toEigen(m.pose.pose.orientation), StateEstimator::Mat6::Zero());
  }

  void onPoseSensor(const geometry_msgs::PoseWithCovarianceStamped& m) {
    pose(m.header.stamp, toEigen(m.pose.pose.position), toEigen(m.pose.pose.orientation),
         covarianceFromMsg(m.pose.covariance));
  }

  // The pose at `at` (an IMU sample's stamp: the simulator sends tf at every step), else the newest one (the IMU
  // ahead of tf; the estimator turns it on by the gyro). The listener fills the buffer from its own thread, so the
  // newest tf can be newer than an IMU sample still in the queue: taken then, it would be stamped too early.
  void pollTf(const ros::Time& at = ros::Time(0)) {
    geometry_msgs::TransformStamped tf;
    if (!lookupPose(at, &tf) && (at.isZero() || !lookupPose(ros::Time(0), &tf))) return;
    if (have_tf_ && tf.header.stamp <= last_tf_) return;
    have_tf_ = true;
    last_tf_ = tf.header.stamp;
    pose(tf.header.stamp, toEigen(tf.transform.translation), toEigen(tf.transform.rotation),
         StateEstimator::Mat6::Zero());
  }

  // world -> uav/imu at `at` (0: the newest); false if the buffer has none there.
  bool lookupPose(const ros::Time& at, geometry_msgs::TransformStamped* tf) const {
    try {
      *tf = tf_buffer_->lookupTransform("world", "uav/imu", at);
      return true;
    } catch (const tf2::TransformException&) {
      return false;
    }
  }

  void pose(const ros::Time& stamp, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
            const StateEstimator::Mat6& cov) {
    const std::optional<Odometry> o = stage_->pose(stamp.toSec(), p, q, cov);
    if (!clock_sub_) publish(o, stamp);  // with a /clock subscription (pose from tf) odometry goes out at the clock
    if (stage_->dropped()) drops_.drop("pose message (not finite, not newer, or older than the IMU buffer)");
  }

  // The odometry the stage made due, stamped exactly with the input's (tick's) stamp.
  void publish(const std::optional<Odometry>& odom, const ros::Time& stamp) {
    if (!odom) {
      if (!stage_->why().empty())
        DR_ERROR_THROTTLE(1.0, "state_estimator_node: not publishing odometry: %s", stage_->why().c_str());
      return;
    }
    nav_msgs::Odometry o = toMsg(odom->state);
    o.header.stamp = stamp;
    covarianceToMsg(odom->pose_covariance, &o.pose.covariance);
    covarianceToMsg(odom->twist_covariance, &o.twist.covariance);
    lockstep_->publish(odom_out_, o);
    if (!lockstep_->enabled()) lockstep_->tickDone(stamp);
  }

  // Inputs may stop altogether: judge staleness on the node's clock and say why.
  // Also publishes /diagnostics (20 Hz): OK while odometry flows, ERROR with the reason when it stops.
  void onWatchdog(const ros::TimerEvent&) {
    // Lockstep: the estimator's time is the last tick it handled (a stalled upstream is the chain's
    // business, Lockstep); so the clock the bridge keeps going after the finish (~linger) is not a stale pose.
    const bool tick = lockstep_->enabled() && lockstep_->lastTick() >= 0;
    const double now = tick ? lockstep_->lastTick() : ros::Time::now().toSec();
    const StateEstimator& est = stage_->estimator();
    VehicleState s;
    std::string why;
    const bool started = est.latestInput() > -1e299;
    const bool ok = started && est.state(now, &s, &why);
    if (started && !ok) DR_ERROR_THROTTLE(1.0, "state_estimator_node: no odometry: %s", why.c_str());
    diagnostic_msgs::DiagnosticArray arr;
    arr.header.stamp = ros::Time::now();
    std::vector<std::pair<std::string, std::string>> values{{"dropped inputs", std::to_string(est.droppedInputs())}};
    if (const VioEkf* f = est.vio()) {
      const auto& c = f->stats();
      values.insert(values.end(), {
        {"vio diverged", f->diverged() ? f->divergence() : "no"},
        {"vio markers used / rejected / ignored", std::to_string(c.markers_used) + " / " +
                                                      std::to_string(c.markers_rejected) + " / " +
                                                      std::to_string(c.markers_ignored)},
        {"vio ranges used / rejected", std::to_string(c.ranges_used) + " / " + std::to_string(c.ranges_rejected)},
        {"vio position std (m)",
         std::to_string(std::sqrt(f->droneCovariance().block<3, 3>(0, 0).diagonal().maxCoeff()))}});
    }
    using S = diagnostic_msgs::DiagnosticStatus;
    const std::string message = ok ? "publishing" : (started ? "stopped: " + why : "waiting for the first input");
    arr.status.push_back(
        diagnosticStatus("state_estimator: odometry", ok ? S::OK : (started ? S::ERROR : S::WARN), message, values));
    diag_pub_.publish(arr);
  }

  std::unique_ptr<EstimatorStage> stage_;
  std::string pose_source_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Time last_tf_;
  bool have_tf_ = false;
  DropCounter drops_{"state_estimator_node inputs"};
  ros::Publisher diag_pub_;
  std::unique_ptr<Lockstep> lockstep_;
  int odom_out_ = 0;
  int gates_out_ = 0;
  double range_max_ = 20.0;
  ros::Timer watchdog_;
  ros::Subscriber clock_sub_;
};

}  // namespace dr

DR_NODE(StateEstimatorNode, StateEstimatorNodelet, state_estimator)
