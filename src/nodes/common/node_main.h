// One class per node, run two ways: as a process (the node's executable, src/nodes/main.cpp) or as a
// nodelet in a manager (race.launch nodelets:=true, nodelet_plugins.xml). The class is constructed with
// (nh, pnh, name): global and private handles, and its node name ("" = the process's).
#pragma once
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>

#include <memory>
#include <string>

#include "common/ros_common.h"

namespace dr {

// The node as a process: ros::init, its priority, construct (a bad configuration ends the process, runOrDie), spin.
template <class Node>
int runNode(int argc, char** argv, const char* name) {
  ros::init(argc, argv, name);
  runOrDie(name, applyPriority);  // before roscpp starts a thread: they all inherit it
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<Node> node;
  runOrDie(name, [&] { node = std::make_unique<Node>(nh, pnh, std::string()); });
  ros::spin();
  return 0;
}

// The node as a nodelet. Constructed from a one-shot timer on the nodelet's own (single-threaded)
// queue, not in onInit: a node that waits for the simulator's rosparams then does not hold up the
// manager while it loads the others (the sim_bridge nodelet sets them); one nodelet at a time
// (constructNodelet). Its callbacks, wall timers included, run on that queue one at a time, as in the
// process, whatever the manager's number of worker threads. A bad configuration ends the manager, as it
// ends the process: roslaunch then ends the race.
template <class Node>
class NodeletOf : public nodelet::Nodelet {
 private:
  void onInit() override {
    timer_ = getNodeHandle().createWallTimer(
        ros::WallDuration(0.001),
        [this](const ros::WallTimerEvent&) {
          constructNodelet(getName(), [&] { node_ = std::make_unique<Node>(getNodeHandle(), getPrivateNodeHandle(), getName()); });
        },
        true);
  }
  std::unique_ptr<Node> node_;
  ros::WallTimer timer_;
};

}  // namespace dr

// Node `Class` as the executable's <name>Main (main.cpp) and as the nodelet dr::NodeletName (nodelet_plugins.xml).
#define DR_NODE(Class, NodeletName, name)                                             \
  namespace dr {                                                                      \
  using NodeletName = NodeletOf<Class>;                                               \
  int name##Main(int argc, char** argv) { return runNode<Class>(argc, argv, #name); } \
  }                                                                                   \
  PLUGINLIB_EXPORT_CLASS(dr::NodeletName, nodelet::Nodelet)
