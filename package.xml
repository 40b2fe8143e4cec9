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

  <!-- scripts/install_deps.sh installs exactly the Debian packages these keys resolve to (plus the C++
       toolchain); test/deps/check_deps.py checks the two lists against each other and against the code. -->
  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend>cmake</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_depend>benchmark</build_depend>                <!-- src/tools/bench_* -->
  <build_depend>pybind11-dev</build_depend>             <!-- python/bindings: drone_racing.core -->
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_msgs</depend>
  <depend>rosbag_storage</depend>   <!-- race_recorder_node: lockstep bags -->
  <depend>topic_tools</depend>
  <depend>nodelet</depend>         <!-- the nodes as nodelets (race.launch nodelets:=true) -->
  <depend>pluginlib</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>libopencv-dev</depend>
  <depend>libceres-dev</depend>

  <!-- launch files, scripts/ (race.sh, reports, rviz trail) -->
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- campaigns: scripts/campaign.py (Dask distributed), scripts/tune.py (Optuna) -->
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-optuna</exec_depend>
  <exec_depend>python3-pandas</exec_depend>
  <!-- the Python package: scripts/python_env.sh makes .venv (python/requirements.txt: Gymnasium from PyPI) -->
  <exec_depend>python3-venv</exec_depend>

  <!-- test/: gtest units, rostest races, the rviz screenshot under Xvfb -->
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosbash</test_depend>
  <test_depend>rostopic</test_depend>
  <test_depend>rosgraph</test_depend>                  <!-- test/integration/race_vio_check.py: the node graph on the master -->
  <test_depend>genpy</test_depend>                     <!-- test/tools/test_msg_md5.py -->
  <test_depend>python3-rospkg</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>x11-apps</test_depend>
  <test_depend>imagemagick</test_depend>
  <test_depend>catkin-lint</test_depend>               <!-- test/deps/check_deps.py: catkin_lint -W2 -->
  <test_depend>iproute2</test_depend>                  <!-- test/integration/network_check.py: two network namespaces -->
  <!-- scripts/sanitize.sh: ASan + UBSan build and libFuzzer targets -->
  <test_depend>clang</test_depend>
  <test_depend>libclang-rt-14-dev</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
    <drone_racing plugin="${prefix}/plugins.xml"/>
  </export>
</package>
