// sim_bridge: the FlightGoggles-style simulator as a ROS node. Wraps dr::RaceSession (src/core/sim: the
// simulator and the race's rules) and speaks FlightGoggles' topics and frames; publishes /clock. Pacing: `lockstep`
// (each control period publishes a lockstep tick (common/lockstep.h) and waits, with a timeout, for the racer's command
// stamped for that period; every racing node is in the chain, so a race does not depend on machine load
// and is the batch racer's race) or `realtime` (with a real-time factor).
// Either way it watches the racing nodes' ticks (~lockstep_nodes): a node that is gone or falls behind is
// reported on /diagnostics and in results.yaml (nodes:).
#include <diagnostic_msgs/DiagnosticArray.h>
#include <drone_racing/RaceStatus.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Range.h>
#include <std_msgs/Empty.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <visualization_msgs/MarkerArray.h>

#include <atomic>
#include <csignal>
#include <map>
#include <chrono>
#include <cstdio>
#include <condition_variable>
#include <memory>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include "common/lockstep.h"
#include "common/node_main.h"
#include "common/ros_common.h"
#include "sim/pose_sensor.h"
#include "sim/race_session.h"

namespace dr {
namespace {

std::atomic<bool> g_sigint{false};
void onSigint(int) { g_sigint = true; }

// results.yaml's keys of the command gate's verdicts.
const std::pair<CommandGate::Verdict, const char*> kVerdicts[] = {
    {CommandGate::Verdict::Accepted, "accepted"}, {CommandGate::Verdict::Clamped, "clamped"},
    {CommandGate::Verdict::NotFinite, "not_finite"}, {CommandGate::Verdict::Future, "future"},
    {CommandGate::Verdict::Past, "past"}};

class SimBridge {
 public:
  // name: "" as a process; the nodelet's name as a nodelet (its handles then are the nodelet's).
  SimBridge(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& name)
      : nh_(nh), pnh_(pnh), nodelet_(!name.empty()) {
    YamlFile vehicle = loadConfigParam(pnh_, "vehicle", ConfigKind::Vehicle);
    params_ = SimParams::fromYaml(vehicle);
    // The course: ~course (a course file, config/courses/README.md), else FlightGoggles' ~challenge +
    // ~nominal if given, else config/courses/alphapilot_final.yaml (the AlphaPilot final course from the
    // AlphaPilot data folder: ~alphapilot_data, $DR_ALPHAPILOT_DATA or ../shared/alphapilot). A relative
    // ~gates_file is in that folder.
    const std::string data = pnh_.param<std::string>("alphapilot_data", "");
    const std::string course = pnh_.param<std::string>("course", "");
    std::string challenge = pnh_.param<std::string>("challenge", ""), nominal = pnh_.param<std::string>("nominal", "");
    if (!course.empty() && (!challenge.empty() || !nominal.empty()))
      throw ConfigError("~course and ~challenge/~nominal: give one course, not both");
    if (!challenge.empty() || !nominal.empty()) {
      if (challenge.empty()) challenge = alphapilotFile("challenge_final.yaml", data);
      if (nominal.empty()) nominal = alphapilotFile("nominal_gate_locations.yaml", data);
      course_ = std::make_unique<Course>(Course::load(challenge, nominal));
    } else {
      course_ = std::make_unique<Course>(Course::loadFile(course.empty() ? Course::defaultFile() : course, data));
    }
    std::string gates = pnh_.param<std::string>("gates", "seed");
    std::string gates_file = pnh_.param<std::string>("gates_file", "");
    if (!gates_file.empty()) gates_file = alphapilotFile(gates_file, data);
    int seed = pnh_.param("seed", 0);
    if (gates == "seed") {
      if (seed < 0) throw ConfigError("~seed: value " + std::to_string(seed) + " must be >= 0");
      course_->setTrueFromSeed(static_cast<uint64_t>(seed));
    } else if (gates == "locations") {
      course_->setTrueFromLocations(gates_file);
    } else if (gates == "perturbation") {
      course_->setTrueFromPerturbation(gates_file);
    } else if (gates == "nominal") {
      course_->setTrueNominal();
    } else {
      throw ConfigError("~gates: value '" + gates + "' is not one of seed | locations | perturbation | nominal");
    }
    params_.vehicle.process_noise = pnh_.param("process_noise", params_.vehicle.process_noise);
    params_.camera.pixel_noise_std = pnh_.param("pixel_noise_std", params_.camera.pixel_noise_std);
    params_.camera.dropout_probability = pnh_.param("dropout_probability", params_.camera.dropout_probability);
    params_.camera.mislabel_probability = pnh_.param("mislabel_probability", params_.camera.mislabel_probability);
    const auto noise_seed = static_cast<uint64_t>(pnh_.param("noise_seed", 1));

    const std::string pose_cfg = pnh_.param<std::string>("pose_sensor", "");
    if (!pose_cfg.empty()) {
      const YamlFile f = loadConfig(pose_cfg, ConfigKind::Estimator, vehicle.file());
      pose_sensor_ = std::make_unique<PoseSensor>(PoseSensor::Params::fromYaml(f.child("pose_sensor")), noise_seed + 7);
    }

    pacing_ = pnh_.param<std::string>("pacing", "lockstep");
    if (pacing_ != "lockstep" && pacing_ != "realtime")
      throw ConfigError("~pacing: value '" + pacing_ + "' is not one of lockstep | realtime");
    // Lockstep: 0 (default) = as fast as the chain allows, > 0 = paced at that factor. Realtime: > 0, default 1.
    rtf_ = pnh_.param("real_time_factor", pacing_ == "lockstep" ? 0.0 : 1.0);
    if (!(rtf_ >= (pacing_ == "lockstep" ? 0.0 : 1e-9) && rtf_ <= 100.0))
      throw ConfigError("~real_time_factor: value " + std::to_string(rtf_) + " outside " +
                        (pacing_ == "lockstep" ? "[0" : "(0") + ", 100] (pacing " + pacing_ + ")");
    // The race's rules (sim/race_session.h): the control period, the time limit, the world after the finish.
    RaceSession::Params race;
    race.control_period_steps = control_period_steps_ = pnh_.param("control_period_steps", 4);
    race.max_time = pnh_.param("max_sim_time", 0.0);  // 0 = only the challenge timeout
    race.linger = pnh_.param("linger", 0.5);
    race.lockstep = pacing_ == "lockstep";
    session_ = std::make_unique<RaceSession>(params_, *course_, noise_seed, race);  // refuses a bad value
    // Longer than the racing nodes' own lockstep timeout (1 s): when one of them is lost the others
    // answer after theirs, and the controller's fail-safe command comes in time.
    lockstep_timeout_ = pnh_.param("lockstep_timeout", 3.0);
    first_command_timeout_ = pnh_.param("first_command_timeout", 60.0);
    results_path_ = pnh_.param<std::string>("results", "");
    exit_on_finish_ = pnh_.param("exit_on_finish", true);

    if (!results_path_.empty()) std::remove(results_path_.c_str());  // never leave a stale result
    nodes_timeout_ = pnh_.param("node_timeout", 1.0);
    std::vector<std::string> nodes, followers;
    pnh_.param("lockstep_nodes", nodes, nodes);
    // Nodes downstream of the controller that the simulator waits for too, one control period behind
    // (race_recorder: so that a lockstep bag holds every message).
    pnh_.param("lockstep_followers", followers, followers);
    // In a lockstep chain only the chain's last racing node (the controller) may command the drone:
    // a command from another publisher is dropped and counted (a forger cannot shift the race).
    command_source_ = pnh_.param<std::string>("command_source", nodes.empty() || pacing_ != "lockstep"
                                                                    ? std::string() : nodes.back());
    if (!command_source_.empty() && command_source_[0] != '/') command_source_ = "/" + command_source_;
    setGateParams();
    // Every message of a period is listed in its lockstep tick (also the ones no racing node reads:
    // a recorder in the chain gets them all).
    lockstep_ = std::make_unique<Lockstep>(nh_, pacing_ == "lockstep", std::vector<std::string>{}, 1.0, name);
    clock_pub_ = lockstep_->advertise<rosgraph_msgs::Clock>("/clock", 100);
    // Latched where the start state is repeated (see waitForCommand): a late listener gets the start tf from
    // the latch, as a repeat of its stamp would make tf2 warn TF_REPEATED_DATA.
    tf_pub_ = lockstep_->advertise<tf2_msgs::TFMessage>("/tf", 100, pacing_ == "realtime" || nodes.empty());
    truth_pub_ = lockstep_->advertise<nav_msgs::Odometry>("/uav/ground_truth/odometry", 100);
    pose_pub_ = lockstep_->advertise<geometry_msgs::PoseWithCovarianceStamped>("/uav/sensors/pose", 100);
    imu_pub_ = lockstep_->advertise<sensor_msgs::Imu>("/uav/sensors/imu", 100);
    beacons_pub_ = lockstep_->advertise<drone_racing::IRMarkerArray>("/uav/camera/left/ir_beacons", 10);
    info_pub_ = lockstep_->advertise<sensor_msgs::CameraInfo>("/uav/camera/left/camera_info", 10);
    range_pub_ = lockstep_->advertise<sensor_msgs::Range>("/uav/sensors/downward_laser_rangefinder", 10);
    collision_pub_ = lockstep_->advertise<std_msgs::Empty>("/uav/collision", 10, true);
    status_pub_ = lockstep_->advertise<drone_racing::RaceStatus>("/drone_racing/race_status", 10, true);
    diag_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
    nodes.insert(nodes.end(), followers.begin(), followers.end());
    for (const std::string& n : nodes)
      watched_[n].sub = nh_.subscribe<drone_racing::LockstepTick>(
          lockstepTopic(n), 1000, [this, n](const drone_racing::LockstepTick::ConstPtr& m) { onNodeTick(n, *m); });
    for (const std::string& n : followers) watched_[n].follower = true;
    gates_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("/drone_racing/sim/gates", 1, true);
    vehicle_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("/drone_racing/sim/vehicle", 10);
    // (onCommand takes the message event: its publisher's name.)
    cmd_sub_ =
        nh_.subscribe("/uav/input/rateThrust", 100, &SimBridge::onCommand, this, ros::TransportHints().tcpNoDelay());

    publishStaticTf();
    publishGateMarkers();
    ROS_INFO("[race] course '%s', true gates: %s, %zu race gates, pacing %s%s",
             course_->challengeName().c_str(), course_->trueSource().c_str(),
             course_->raceGateNames().size(), pacing_.c_str(),
             rtf_ > 0 ? (" x" + std::to_string(rtf_)).c_str() : " (as fast as the chain allows)");
  }

  // The race loop. As a process it spins the global queue itself; as a nodelet the manager serves
  // the nodelet's queue and this runs on the nodelet's own thread.
  void run() {
    ros::AsyncSpinner spinner(1);
    if (!nodelet_) spinner.start();
    const double dt = params_.vehicle.dt;
    if (pacing_ == "lockstep") waitForNodes();
    auto wall_start = std::chrono::steady_clock::now();
    publishState();  // t = 0, so the estimator can start before the first command
    if (pose_sensor_) {  // its sample at rest (t = 0), delivered after its latency, as the batch racer delivers it
      const auto& s0 = sim().quadrotor().state();
      pose_sensor_->push(0.0, s0.p, s0.q);
    }
    while (ros::ok() && !g_sigint) {
      if (session_->controlTick()) {
        checkNodes();
        lockstep_->tickDone(ros::Time(sim().time()));  // lockstep: the racing nodes' turn; realtime: heartbeat
        // Lockstep waits for every control period's command; both modes wait for the first one.
        if (pacing_ == "lockstep" || !have_command_) {
          if (!waitForCommand(sim().time())) break;
          if (sim().steps() == 0) wall_start = std::chrono::steady_clock::now();
        }
        std::lock_guard<std::mutex> lock(mutex_);
        session_->takeCommand();  // the command offered last (onCommand), if a new one came
      }
      if (rtf_ > 0)  // realtime, or a paced lockstep race
        std::this_thread::sleep_until(wall_start + std::chrono::duration<double>((sim().steps() + 1) * dt / rtf_));
      const Simulator::StepOutput out = session_->step();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        sim_time_ = sim().time();
      }
      publishStep(out);
      logGateEvents();
      if (out.finished && !finished_) finish();  // the world goes on for ~linger s, the racer flying
      if (finished_ && !sim().collisionAfterFinish().empty())
        ROS_ERROR("[race] after the finish: the drone hit %s at t = %.3f s", sim().collisionAfterFinish().c_str(),
                  sim().time());
      if (session_->done()) break;
    }
    if (finished_) end();
    if ((g_sigint || !ros::ok()) && !finished_) {  // roslaunch ends the race (a required node died, or Ctrl-C)
      checkNodes();
      ROS_WARN("[race] interrupted at t = %.3f s", sim().time());
      sim().interrupt();
      finish();
      end();
    }
    if (!nodelet_) spinner.stop();
  }

 private:
  // FlightGoggles puts the nominal gates and their bounds on the parameter server (never the truth).
  void setGateParams() {
    nh_.setParam("/uav/gate_width", course_->gateWidth());
    nh_.setParam("/uav/timeout", course_->timeout());
    for (const Gate& g : course_->nominalGates()) {
      XmlRpc::XmlRpcValue loc;  // [[x, y, z] x4]
      for (int k = 0; k < 4; ++k)
        for (int i = 0; i < 3; ++i) loc[k][i] = g.corners[k][i];
      nh_.setParam("/uav/" + g.name + "/nominal_location", loc);
      // FlightGoggles' [dx, dy, yaw_deg]; a course file's dz and tilt bounds follow when it has them.
      std::vector<double> bound{g.perturbation_bound.x(), g.perturbation_bound.y(), g.perturbation_bound.z()};
      if (g.bound_dz != 0 || g.bound_tilt_deg != 0) bound.insert(bound.end(), {g.bound_dz, g.bound_tilt_deg});
      nh_.setParam("/uav/" + g.name + "/perturbation_bound", bound);
    }
    const auto& p = course_->initPosition();
    const auto& q = course_->initOrientation();
    nh_.setParam("/uav/flightgoggles_uav_dynamics/init_pose",
                 std::vector<double>{p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()});
    nh_.setParam("/uav/gate_names", course_->raceGateNames());  // last: the racing nodes wait for it, then the rest
  }

  void onCommand(const ros::MessageEvent<drone_racing::RateThrust const>& e) {
    RateThrustCommand c = fromMsg(*e.getMessage());
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // A nodelet's commands carry its manager's name: as a nodelet, commands from this process are the
      // controller nodelet's (a forger in another process is still dropped).
      const bool same_process = nodelet_ && e.getPublisherName() == ros::this_node::getName();
      if (!command_source_.empty() && e.getPublisherName() != command_source_ && !same_process) {
        ++foreign_commands_;
        DR_WARN_THROTTLE(1.0, "[race] command from %s, not %s: dropped (%lu so far)", e.getPublisherName().c_str(),
                         command_source_.c_str(), static_cast<unsigned long>(foreign_commands_));
        return;
      }
      // Only the current period's command, clamped to the vehicle (sim/command_gate.h).
      const CommandGate::Verdict v = session_->offer(&c, sim_time_);
      if (v == CommandGate::Verdict::NotFinite || v == CommandGate::Verdict::Future ||
          v == CommandGate::Verdict::Past) {
        bad_commands_.drop(std::string(CommandGate::name(v)) + " (stamp " + std::to_string(c.t) + " s, sim time " +
                           std::to_string(sim_time_) + " s, thrust " + std::to_string(c.thrust) + " N)");
        return;
      }
      if (v == CommandGate::Verdict::Clamped)
        DR_WARN_THROTTLE(1.0, "[race] command clamped to the vehicle's limits (%lu so far): thrust <= %.2f N, "
                               "|rate| <= %.1f rad/s",
                          static_cast<unsigned long>(session_->gate().count(v)), params_.vehicle.maxThrust(),
                          params_.vehicle.rate_input_max);
      have_command_ = true;
      last_stamp_ = std::max(last_stamp_, c.t);
    }
    cv_.notify_all();
  }

  // Lockstep: wait until a command stamped for this control period (stamp >= t) has arrived.
  bool waitForCommand(double t) {
    const double tol = 0.25 * params_.vehicle.dt;
    auto start = std::chrono::steady_clock::now();
    auto last_republish = start;
    std::unique_lock<std::mutex> lock(mutex_);
    const double previous = t - control_period_steps_ * params_.vehicle.dt;
    while (ros::ok() && !g_sigint) {
      // Lockstep: the command for t, and the followers done with the previous tick.
      if (have_command_ && last_stamp_ >= t - tol &&
          (pacing_ != "lockstep" || previous < -tol || followersAt(previous, lock, 0.0)))
        return true;
      cv_.wait_for(lock, std::chrono::milliseconds(20));
      auto now = std::chrono::steady_clock::now();
      double waited = std::chrono::duration<double>(now - start).count();
      if (!have_command_) {
        // Before the first command: keep publishing the initial state so the racer can start, unless the
        // racer is a lockstep chain (~lockstep_nodes): its nodes were connected before t = 0
        // (waitForNodes) and a repeat would break the batch race's message sequence.
        if ((pacing_ == "realtime" || watched_.empty()) && now - last_republish > std::chrono::milliseconds(100)) {
          lock.unlock();
          publishState(false);
          if (last_pose_) publishPose(*last_pose_);
          lock.lock();
          last_republish = now;
        }
        DR_INFO_THROTTLE(5.0, "[race] waiting for the first command on /uav/input/rateThrust");
        if (waited > first_command_timeout_) {
          ROS_ERROR("no command on /uav/input/rateThrust within %.0f s: ending the run", first_command_timeout_);
          lock.unlock();
          sim().interrupt();
          finish();
          return false;
        }
      } else if (waited > lockstep_timeout_) {
        ++lockstep_timeouts_;
        if (last_stamp_ >= t - tol)  // the command is there; a follower (the recorder) is not done
          DR_WARN_THROTTLE(1.0, "lockstep: a follower has not finished t = %.4f s within %.2f s wall (%d times): "
                                "going on without it", previous, lockstep_timeout_, lockstep_timeouts_);
        else
          DR_WARN_THROTTLE(1.0, "lockstep: no command for t = %.4f s within %.2f s wall (%d times): using the last one",
                           t, lockstep_timeout_, lockstep_timeouts_);
        return true;
      }
    }
    return false;
  }

  // Lockstep start: every racing node says it is connected (a `ready` tick) before t = 0.
  void waitForNodes() {
    auto start = ros::WallTime::now();
    while (ros::ok() && !g_sigint) {
      std::string missing;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (const auto& [name, w] : watched_)
          if (!w.seen) missing += " " + name;
      }
      if (missing.empty()) break;
      const double waited = (ros::WallTime::now() - start).toSec();
      if (waited > first_command_timeout_) {
        ROS_ERROR("[race] lockstep: not ready after %.0f s:%s; starting without them (the race is not repeatable)",
                  waited, missing.c_str());
        break;
      }
      DR_INFO_THROTTLE(5.0, "[race] lockstep: waiting for the racing nodes:%s", missing.c_str());
      ros::WallDuration(0.01).sleep();
    }
    ros::WallDuration(0.2).sleep();  // the publishers' side of the last connections
  }

  void onNodeTick(const std::string& name, const drone_racing::LockstepTick& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    Watched& w = watched_[name];
    w.seen = true;  // a `ready` tick, or any tick
    w.last_wall = ros::WallTime::now();
    if (m.ready) return;
    w.last_tick = std::max(w.last_tick, m.header.stamp.toSec());
    if (w.follower) cv_.notify_all();
  }

  // Lockstep: the followers have handled tick t (a lost one is not waited for); false after `timeout` s.
  bool followersAt(double t, std::unique_lock<std::mutex>& lock, double timeout) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    const double tol = 0.25 * params_.vehicle.dt;
    auto behind = [&] {
      for (const auto& [name, w] : watched_)
        if (w.follower && !w.lost && w.last_tick < t - tol) return true;
      return false;
    };
    while (behind() && ros::ok() && !g_sigint)
      if (cv_.wait_until(lock, until) == std::cv_status::timeout) return !behind();
    return true;
  }

  // At each control tick: a racing node whose process is gone, that stopped ticking (lockstep) or that
  // is far behind the simulator (realtime) is lost; one a few periods behind is reported as behind.
  void checkNodes() {
    std::lock_guard<std::mutex> lock(mutex_);
    const double t = sim().time(), period = control_period_steps_ * params_.vehicle.dt;
    const ros::WallTime now = ros::WallTime::now();
    for (auto& [name, w] : watched_) {
      if (!w.seen || w.lost) continue;
      std::string why;
      const double lag = w.last_tick < 0 ? 0.0 : t - w.last_tick;
      if (w.sub.getNumPublishers() == 0) {
        why = "gone (its tick topic has no publisher: the process ended)";
      } else if (pacing_ == "lockstep" && w.last_tick >= 0 && lag > period + 1e-9 &&
                 (now - w.last_wall).toSec() > nodes_timeout_) {
        why = "stalled (no tick for " + std::to_string((now - w.last_wall).toSec()) + " s of wall time)";
      } else if (pacing_ == "realtime" && w.last_tick >= 0) {
        w.max_lag = std::max(w.max_lag, lag);
        if (lag > 0.5) why = "behind the simulator by " + std::to_string(lag) + " s";
        else if (lag > 3 * period + 1e-9)
          DR_WARN_THROTTLE(2.0, "[race] %s is %.3f s behind the simulator (realtime pacing)", name.c_str(), lag);
      }
      if (!why.empty()) {
        w.lost = true;
        w.why = why + ", at t = " + std::to_string(t) + " s";
        ROS_ERROR("[race] racing node %s lost: %s", name.c_str(), w.why.c_str());
      }
    }
    if ((now - last_diag_).toSec() < 0.5) return;
    last_diag_ = now;
    diagnostic_msgs::DiagnosticArray arr;
    arr.header.stamp = ros::Time(t);
    for (const auto& [name, w] : watched_) {
      using S = diagnostic_msgs::DiagnosticStatus;
      const double lag = w.last_tick < 0 ? 0.0 : t - w.last_tick;
      const bool behind = lag > 3 * period + 1e-9;
      arr.status.push_back(diagnosticStatus(
          "sim_bridge: node " + name, w.lost ? S::ERROR : (!w.seen || behind ? S::WARN : S::OK),
          w.lost ? "lost: " + w.why
                 : (!w.seen ? "not seen yet" : (behind ? "behind by " + std::to_string(lag) + " s" : "ticking")),
          {{"max lag (s)", std::to_string(w.max_lag)}}));
    }
    diag_pub_.publish(arr);
  }

  // "[race] gate k of N" once per gate that fired (failed ones when a later gate skipped them).
  void logGateEvents() {
    const auto& g = sim().referee().gates();
    logged_.resize(g.size(), false);
    for (size_t i = 0; i < g.size(); ++i) {
      if (logged_[i] || !(g[i].passed || g[i].failed)) continue;
      logged_[i] = true;
      if (g[i].passed)
        ROS_INFO("[race] gate %zu of %zu (%s) at %.2f s", i + 1, g.size(), g[i].name.c_str(), g[i].time);
      else
        ROS_WARN("[race] gate %zu of %zu (%s) missed", i + 1, g.size(), g[i].name.c_str());
    }
  }

  void publishState(bool with_tf = true) {
    const ros::Time stamp(sim().time());
    rosgraph_msgs::Clock clock;
    clock.clock = stamp;
    lockstep_->publish(clock_pub_, clock);
    const auto& s = sim().quadrotor().state();
    tf2_msgs::TFMessage tfs;  // /tf as tf2_ros's broadcaster sends it, but listed in the tick (a recorder gets all)
    geometry_msgs::TransformStamped& tf = tfs.transforms.emplace_back();
    tf.header.stamp = stamp;
    tf.header.frame_id = "world";
    tf.child_frame_id = "uav/imu";
    tf.transform.translation = toVector3(s.p);
    tf.transform.rotation = toQuaternion(s.q);
    if (with_tf) lockstep_->publish(tf_pub_, tfs);
    lockstep_->publish(truth_pub_, toMsg(sim().truthState(), "world", "uav/imu"));
  }

  sensor_msgs::Imu imuMsg(const ImuSample& sample) const {
    sensor_msgs::Imu imu;
    imu.header.stamp = ros::Time(sim().time());
    imu.header.frame_id = "uav/imu";
    imu.orientation_covariance[0] = -1.0;  // no orientation, as FlightGoggles
    imu.angular_velocity = toVector3(sample.gyro);
    imu.linear_acceleration = toVector3(sample.accel);
    for (int i = 0; i < 3; ++i) {
      imu.angular_velocity_covariance[4 * i] = params_.vehicle.gyro_variance;
      imu.linear_acceleration_covariance[4 * i] = params_.vehicle.accel_variance;
    }
    return imu;
  }

  void publishStep(const Simulator::StepOutput& out) {
    publishState();
    const double t = sim().time();
    const ros::Time stamp(t);
    const auto& s = sim().quadrotor().state();
    if (pose_sensor_) {  // before the IMU sample, as the batch racer delivers them
      pose_sensor_->push(t, s.p, s.q);
      for (const PoseMeasurement& m : pose_sensor_->poll(t)) publishPose(m);
    }
    if (out.imu) lockstep_->publish(imu_pub_, imuMsg(out.imu_sample));
    if (out.camera) {
      const ros::Time rendered(out.camera_stamp);  // = stamp unless the vehicle file sets camera.latency
      drone_racing::IRMarkerArray arr;
      arr.header.stamp = rendered;
      arr.header.frame_id = "uav/camera/left";
      for (const auto& m : out.markers) {
        drone_racing::IRMarker& mk = arr.markers.emplace_back();
        mk.landmarkID.data = m.gate;
        mk.markerID.data = std::to_string(m.id);
        mk.x = static_cast<float>(m.px.x());
        mk.y = static_cast<float>(m.px.y());
      }
      lockstep_->publish(beacons_pub_, arr);
      lockstep_->publish(info_pub_, cameraInfo(rendered));
    }
    if (out.range) {
      sensor_msgs::Range r;
      r.header.stamp = stamp;
      r.header.frame_id = "uav/imu";
      r.radiation_type = sensor_msgs::Range::INFRARED;
      // FlightGoggles' convention: negative along -z of uav/imu, -(max + 1) when nothing is hit (no field of
      // view; max_range 0).
      r.min_range = static_cast<float>(-params_.range_max);
      r.range = static_cast<float>(flightgogglesRange(out.range_value, params_.range_max));
      lockstep_->publish(range_pub_, r);
    }
    if (out.collision) lockstep_->publish(collision_pub_, std_msgs::Empty());
    if (sim().steps() % 48 == 0 || out.finished) publishStatus(out.finished);  // 20 Hz
    if (sim().steps() % 32 == 0) publishVehicleMarker();                       // 30 Hz
  }

  void publishPose(const PoseMeasurement& m) {
    geometry_msgs::PoseWithCovarianceStamped pm;
    pm.header.stamp = ros::Time(m.t);
    pm.header.frame_id = "world";
    pm.pose.pose.position = toPoint(m.p);
    pm.pose.pose.orientation = toQuaternion(m.q);
    covarianceToMsg(m.covariance, &pm.pose.covariance);
    lockstep_->publish(pose_pub_, pm);
    last_pose_ = m;
  }

  sensor_msgs::CameraInfo cameraInfo(const ros::Time& stamp) const {
    const CameraParams& c = params_.camera;
    sensor_msgs::CameraInfo info;
    info.header.stamp = stamp;
    info.header.frame_id = "uav/camera/left";
    info.width = c.width;
    info.height = c.height;
    info.distortion_model = "plumb_bob";
    info.D = {0, 0, 0, 0, 0};
    info.K = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    info.P = {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0};
    return info;
  }

  void publishStatus(bool finished) {
    const Referee& ref = sim().referee();
    drone_racing::RaceStatus st;
    st.header.stamp = ros::Time(sim().time());
    st.armed = sim().quadrotor().armed();
    st.finished = finished;
    switch (ref.outcome()) {
      case Referee::Outcome::Running: st.outcome = st.armed ? st.RUNNING : st.WAITING; break;
      case Referee::Outcome::Completed: st.outcome = st.COMPLETED; break;
      case Referee::Outcome::Collision: st.outcome = st.COLLISION; break;
      case Referee::Outcome::Timeout: st.outcome = st.TIMEOUT; break;
      case Referee::Outcome::Interrupted: st.outcome = st.INTERRUPTED; break;
    }
    st.gates_passed = ref.gatesPassed();
    st.gates_total = ref.gates().size();
    if (ref.nextGate() < static_cast<int>(ref.gates().size())) st.next_gate = ref.gates()[ref.nextGate()].name;
    st.race_time = ref.started() ? ref.raceTime() : 0.0;
    st.lap_time = ref.outcome() == Referee::Outcome::Completed ? ref.lapTime() : 0.0;
    st.score = ref.score();
    lockstep_->publish(status_pub_, st);
  }

  void publishStaticTf() {
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = ros::Time(0);
    tf.header.frame_id = "uav/imu";
    tf.child_frame_id = "uav/camera/left";
    tf.transform.rotation = toQuaternion(params_.camera.q_body_camera);
    static_tf_.sendTransform(tf);
  }

  // True gates green, nominal gates grey; race gates thicker; frame bars as boxes.
  void publishGateMarkers() {
    visualization_msgs::MarkerArray arr;
    int id = 0;
    auto outline = [&](const Gate& g, const std::string& ns, float r, float gr, float b, double width) {
      auto m = worldMarker(ns, id++, visualization_msgs::Marker::LINE_STRIP, width, r, gr, b, 1.0f);
      addOutline(g.corners, &m);
      arr.markers.push_back(m);
    };
    const auto& names = course_->raceGateNames();
    auto is_race = [&](const std::string& n) { return std::find(names.begin(), names.end(), n) != names.end(); };
    for (const Gate& g : course_->nominalGates()) outline(g, "nominal_gates", 0.6f, 0.6f, 0.6f, 0.05);
    for (const Gate& g : course_->trueGates())
      outline(g, is_race(g.name) ? "true_race_gates" : "true_other_gates", 0.1f, 0.9f, 0.2f,
              is_race(g.name) ? 0.12 : 0.06);
    for (const auto& box : sim().frames().boxes()) {
      auto& m = arr.markers.emplace_back(
          worldMarker("gate_frames", id++, visualization_msgs::Marker::CUBE, 0.0, 0.9f, 0.5f, 0.1f, 0.5f));
      m.pose.position = toPoint(box.center);
      m.pose.orientation = toQuaternion(Eigen::Quaterniond(box.axes));
      m.scale = toVector3(2 * box.half);
    }
    gates_pub_.publish(arr);
  }

  void publishVehicleMarker() {
    const auto& s = sim().quadrotor().state();
    visualization_msgs::MarkerArray arr;
    auto m = worldMarker("vehicle", 0, visualization_msgs::Marker::ARROW, 0.1, 1.0f, 0.1f, 0.1f, 1.0f);
    m.header.stamp = ros::Time(sim().time());
    m.pose.position = toPoint(s.p);
    m.pose.orientation = toQuaternion(s.q);
    m.scale.x = 0.5;
    arr.markers.push_back(m);
    m.id = 1;
    m.type = visualization_msgs::Marker::SPHERE;
    m.scale.x = m.scale.y = m.scale.z = 2 * params_.vehicle.collider_radius;
    m.color.a = 0.4f;
    arr.markers.push_back(m);
    vehicle_pub_.publish(arr);
  }

  // results.yaml, beside FlightGoggles' keys: the messages published per lockstep topic, and each watched
  // racing node, ok or why it was lost, with its largest lag (realtime).
  std::string nodesYaml() {
    std::string y = "published:  # messages per topic (a complete bag has as many)\n", lost;
    for (const auto& [topic, n] : lockstep_->publishedCounts()) y += "  " + topic + ": " + std::to_string(n) + "\n";
    std::lock_guard<std::mutex> lock(mutex_);
    if (watched_.empty()) return y;
    y += "nodes:\n";
    for (const auto& [name, w] : watched_) {
      y += "  " + name + ": {status: " + (w.lost ? "lost" : (w.seen ? "ok" : "never_seen")) +
           ", max_lag: " + std::to_string(w.max_lag) + (w.lost ? ", reason: \"" + w.why + "\"" : "") + "}\n";
      if (w.lost) lost += (lost.empty() ? "" : ", ") + name;
    }
    return y + "lost_nodes: [" + lost + "]\n";
  }

  void finish() {
    finished_ = true;
    const Referee& ref = sim().referee();
    publishStatus(true);
    ROS_INFO("[race] finished: %s, %d of %zu gates, lap time %.3f s, score %.3f, max speed %.2f m/s, "
             "sim time %.2f s, %d invalid commands dropped, %d lockstep timeouts",
             Referee::outcomeName(ref.outcome()).c_str(), ref.gatesPassed(), ref.gates().size(),
             ref.outcome() == Referee::Outcome::Completed ? ref.lapTime() : 0.0, ref.score(), ref.maxSpeed(),
             sim().time(), sim().invalidCommands() + static_cast<int>(bad_commands_.count), lockstep_timeouts_);
    std::string counts;
    for (const auto& [v, key] : kVerdicts)
      counts += std::to_string(session_->gate().count(v)) + " " + CommandGate::name(v) + ", ";
    ROS_INFO("[race] commands: %s%lu from another node than %s", counts.c_str(),
             static_cast<unsigned long>(foreign_commands_),
             command_source_.empty() ? "(any accepted)" : command_source_.c_str());
  }

  // After the finish and the linger: the last tick, then the exit.
  void end() {
    if (pacing_ == "lockstep" && !g_sigint) {
      // A last tick lists the final messages (status); the followers (recorder) get them before the exit.
      lockstep_->tickDone(ros::Time(sim().time()));
      std::unique_lock<std::mutex> lock(mutex_);
      if (!followersAt(sim().time(), lock, 5.0))
        ROS_WARN("[race] lockstep: a follower did not finish the last tick within 5 s (the bag may miss its end)");
    }
    // results.yaml once the world stops: its message counts take in the linger and the last tick.
    if (!results_path_.empty()) {
      try {
        sim().referee().writeResultsYaml(results_path_);
        std::ofstream out(results_path_, std::ios::app);  // ours, beside FlightGoggles' keys
        out << "commands:\n";
        for (const auto& [v, key] : kVerdicts) out << "  " << key << ": " << session_->gate().count(v) << "\n";
        out << "  foreign: " << foreign_commands_ << "\n" << nodesYaml();
        ROS_INFO("[race] results written to %s", results_path_.c_str());
      } catch (const std::exception& e) {
        ROS_ERROR("cannot write results: %s", e.what());
      }
    }
    // Let latched status and the last messages go out before the node exits.
    ros::WallDuration(0.3).sleep();
    if (exit_on_finish_ || g_sigint) ros::shutdown();
  }

  ros::NodeHandle nh_, pnh_;
  bool nodelet_ = false;
  SimParams params_;
  std::unique_ptr<Course> course_;
  std::unique_ptr<RaceSession> session_;  // the simulator and the race's rules; offer/takeCommand under mutex_
  Simulator& sim() { return session_->sim(); }
  const Simulator& sim() const { return session_->sim(); }
  std::unique_ptr<PoseSensor> pose_sensor_;
  std::optional<PoseMeasurement> last_pose_;
  std::string pacing_, results_path_;
  double rtf_ = 1.0, lockstep_timeout_ = 3.0, first_command_timeout_ = 60.0;
  int control_period_steps_ = 4, lockstep_timeouts_ = 0;
  bool exit_on_finish_ = true;
  std::atomic<bool> finished_{false};
  std::vector<bool> logged_;

  std::mutex mutex_;
  std::condition_variable cv_;
  std::atomic<bool> have_command_{false};
  double last_stamp_ = -1.0;
  double sim_time_ = 0.0;  // sim_time_: the clock as the command callback sees it
  DropCounter bad_commands_{"rate-thrust commands"};
  std::string command_source_;  // "" = any publisher
  uint64_t foreign_commands_ = 0;

  std::unique_ptr<Lockstep> lockstep_;
  int clock_pub_ = 0, tf_pub_ = 0, imu_pub_ = 0, beacons_pub_ = 0, info_pub_ = 0, range_pub_ = 0,
      collision_pub_ = 0, truth_pub_ = 0, pose_pub_ = 0, status_pub_ = 0;
  ros::Publisher gates_pub_, vehicle_pub_, diag_pub_;
  ros::Subscriber cmd_sub_;
  // The racing nodes' ticks (lockstep chain or heartbeats): gone, stalled or behind -> /diagnostics, results.
  struct Watched {
    ros::Subscriber sub;
    bool seen = false, lost = false, follower = false;
    double last_tick = -1.0, max_lag = 0.0;
    ros::WallTime last_wall;
    std::string why;
  };
  std::map<std::string, Watched> watched_;
  double nodes_timeout_ = 1.0;
  ros::WallTime last_diag_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
};

}  // namespace

// As a process: our own SIGINT handler, so that when roslaunch ends the race (a required node died)
// results.yaml is still written (outcome interrupted, the lost node named).
int sim_bridgeMain(int argc, char** argv) {
  ros::init(argc, argv, "sim_bridge", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, onSigint);
  std::signal(SIGTERM, onSigint);
  runOrDie("sim_bridge", applyPriority);
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<SimBridge> bridge;
  runOrDie("sim_bridge", [&] { bridge = std::make_unique<SimBridge>(nh, pnh, std::string()); });
  bridge->run();
  return 0;
}

// As a nodelet: constructed in onInit (it sets the rosparams the other nodes wait for), the race loop on
// its own thread; the manager's SIGINT (roscpp's handler) ends the loop as interrupted.
class SimBridgeNodelet : public nodelet::Nodelet {
 public:
  ~SimBridgeNodelet() override {
    if (thread_.joinable()) thread_.join();
  }

 private:
  void onInit() override {
    constructNodelet(getName(), [&] { bridge_ = std::make_unique<SimBridge>(getNodeHandle(), getPrivateNodeHandle(), getName()); });
    thread_ = std::thread([this] { bridge_->run(); });
  }
  std::unique_ptr<SimBridge> bridge_;
  std::thread thread_;
};
}  // namespace dr
PLUGINLIB_EXPORT_CLASS(dr::SimBridgeNodelet, nodelet::Nodelet)
