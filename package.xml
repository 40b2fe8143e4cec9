<?xml version="1.0"?>
<package format="2">
  <name>drone_racing</name>
  <version>0.1.0</version>
  <description>
    Autonomous drone racing for ROS 1: a FlightGoggles-style simulator bridge, state
    estimation, PnP gate perception, long- and short-horizon polynomial planners and
    small-angle / geometric controllers, flying the AlphaPilot 2019 qualifier course.
  </description>
  <maintainer email="dev@drone-racing.local">drone_racing developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>dynamic_reconfigure</depend>

  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>rosbag</exec_depend>
</package>
