// race_recorder: writes a bag of the race. In lockstep it is the last node of the tick chain
// (upstream: the simulator and every racing node), so it gets each message that a tick lists, in the
// chain's order, and the simulator waits for it one control period behind (~lockstep_followers): the
// bag holds every message of the recorded topics, stamped with the sim time of the tick that listed it,
// the same bag on every run. rosbag record, outside the chain, drops messages when the machine is busy.
// In realtime it records what arrives, as rosbag record does.
//   ~bag      output file (default ~/.ros/race.bag)
//   ~topics   topics to record (default: the race's main topics, below)
//   ~lockstep true in a lockstep race
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <topic_tools/shape_shifter.h>

#include <csignal>
#include <map>
#include <string>
#include <vector>

#include "common/lockstep.h"
#include "common/ros_common.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

// The topics each node publishes in its ticks (the recorder's upstream order is the chain's).
const std::vector<std::string> kChain = {"sim_bridge", "state_estimator", "gate_perception", "long_horizon_planner",
                                         "short_horizon_planner", "controller"};
const std::map<std::string, std::string> kSource = {
    {"/clock", "sim_bridge"},
    {"/tf", "sim_bridge"},
    {"/uav/ground_truth/odometry", "sim_bridge"},
    {"/uav/sensors/pose", "sim_bridge"},
    {"/uav/sensors/imu", "sim_bridge"},
    {"/uav/camera/left/ir_beacons", "sim_bridge"},
    {"/uav/camera/left/camera_info", "sim_bridge"},
    {"/uav/sensors/downward_laser_rangefinder", "sim_bridge"},
    {"/uav/collision", "sim_bridge"},
    {"/drone_racing/race_status", "sim_bridge"},
    {"/drone_racing/odometry", "state_estimator"},
    {"/drone_racing/gate_estimates", "gate_perception"},
    {"/drone_racing/long_horizon/trajectory", "long_horizon_planner"},
    {"/drone_racing/reference", "short_horizon_planner"},
    {"/uav/input/rateThrust", "controller"},
};
const std::vector<std::string> kDefaultTopics = {
    "/clock", "/tf", "/tf_static", "/drone_racing/odometry", "/drone_racing/reference", "/drone_racing/race_status",
    "/drone_racing/gate_estimates", "/drone_racing/long_horizon/trajectory", "/uav/input/rateThrust",
    "/uav/ground_truth/odometry", "/uav/camera/left/ir_beacons", "/uav/sensors/imu"};

class Recorder {
 public:
  Recorder() : pnh_("~") {
    const bool lockstep = pnh_.param("lockstep", false);
    path_ = pnh_.param<std::string>("bag", std::string(std::getenv("HOME") ? std::getenv("HOME") : ".") +
                                               "/.ros/race.bag");
    std::vector<std::string> topics = kDefaultTopics;
    pnh_.param("topics", topics, topics);
    bag_.open(path_, rosbag::bagmode::Write);  // throws rosbag::BagException with the path
    lockstep_ = std::make_unique<dr::Lockstep>(nh_, lockstep, kChain, 1.0);
    for (const std::string& topic : topics) {
      const std::string name = ros::names::resolve(topic);
      auto src = kSource.find(name);
      if (lockstep && src != kSource.end()) {
        lockstep_->subscribe<topic_tools::ShapeShifter>(
            name, src->second, [this, name](const topic_tools::ShapeShifter& m) { write(name, m, tick_time_); });
      } else {
        // Not in any tick (/tf_static, a user's topic) or realtime: recorded as it arrives, at sim time now.
        if (lockstep && name != "/tf_static")
          ROS_WARN("race_recorder: %s is not a lockstep topic: recorded as it arrives (it may miss messages)",
                   name.c_str());
        subs_.push_back(nh_.subscribe<topic_tools::ShapeShifter>(
            name, 100000, [this, name](const topic_tools::ShapeShifter::ConstPtr& m) {
              write(name, *m, ros::Time::now());
            }));
      }
    }
    // Each message carries the time of the tick that listed it.
    lockstep_->setDispatchHook([this](const ros::Time& t) { tick_time_ = t; });
    ROS_INFO("race_recorder: %zu topics to %s (%s)", topics.size(), path_.c_str(),
             lockstep ? "lockstep: every listed message" : "as they arrive");
  }

  void close() {
    bag_.close();
    std::string counts;
    for (const auto& [topic, n] : counts_) counts += " " + topic + " " + std::to_string(n);
    ROS_INFO("race_recorder: %s closed, %lu messages:%s", path_.c_str(), static_cast<unsigned long>(total_),
             counts.c_str());
  }

 private:
  void write(const std::string& topic, const topic_tools::ShapeShifter& m, const ros::Time& t) {
    bag_.write(topic, t.isZero() ? ros::Time(0, 1) : t, m);  // a bag's times must be > 0
    ++counts_[topic];
    ++total_;
  }

  ros::NodeHandle nh_, pnh_;
  std::string path_;
  rosbag::Bag bag_;
  std::unique_ptr<dr::Lockstep> lockstep_;
  std::vector<ros::Subscriber> subs_;
  std::map<std::string, uint64_t> counts_;
  uint64_t total_ = 0;
  ros::Time tick_time_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "race_recorder", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  dr::runOrDie("race_recorder", [] {
    Recorder rec;
    ros::AsyncSpinner spinner(1);  // one thread: the bag is written from one place
    spinner.start();
    while (!g_stop && ros::ok()) ros::WallDuration(0.05).sleep();
    spinner.stop();
    rec.close();
  });
  ros::shutdown();
  return 0;
}
