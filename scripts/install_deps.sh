#!/usr/bin/env bash
# Installs every Debian package drone_racing needs (by name, from Debian's archive
# only). Idempotent: it checks what is installed and installs only what is missing.
# Used by the README commands, .ci/run and docker/Dockerfile alike.
set -euo pipefail

PACKAGES=(
  # The Debian packages that package.xml's keys resolve to, and nothing more
  # (test/deps/check_deps.py, in the test suite, checks both lists against each other and the code).
  # C++ toolchain and catkin (buildtool_depend catkin, cmake)
  build-essential cmake catkin
  # depend: ROS C++ headers and libraries (the -dev packages)
  libroscpp-dev libstd-msgs-dev libstd-srvs-dev libgeometry-msgs-dev libsensor-msgs-dev libnav-msgs-dev
  libvisualization-msgs-dev libros-rosgraph-msgs-dev libdiagnostic-msgs-dev
  libnodeletlib-dev libnodeletlib-tools pluginlib-dev
  libtf2-dev libtf2-ros-dev libtf2-eigen-dev libtf2-msgs-dev librosbag-storage-dev librosbag-storage4d libtopic-tools-dev libdynamic-reconfigure-config-init-mutex-dev
  ros-message-generation ros-message-runtime
  # the .msg definitions our messages depend on (generate_messages DEPENDENCIES std_msgs geometry_msgs)
  ros-std-msgs ros-geometry-msgs
  # depend: math, vision, config (eigen, yaml-cpp, libopencv-dev, libceres-dev); build_depend benchmark
  libeigen3-dev libyaml-cpp-dev libopencv-dev libceres-dev libbenchmark-dev
  # Python message modules imported by scripts/ and test/ (the -dev packages bring only C++ headers)
  python3-std-msgs python3-geometry-msgs python3-sensor-msgs python3-nav-msgs
  python3-visualization-msgs python3-rosgraph-msgs python3-diagnostic-msgs python3-dynamic-reconfigure python3-tf2-msgs
  # exec_depend: launch, scripts, reports, rviz
  python3-roslaunch python3-rospy python3-rosbag rviz python3-yaml python3-numpy python3-matplotlib
  # exec_depend: campaigns (scripts/campaign.py on Dask, scripts/tune.py on Optuna)
  python3-distributed python3-optuna python3-pandas
  # test_depend: gtest, rostest, rosrun, rostopic, rospkg, the rviz screenshot under Xvfb
  libgtest-dev python3-rostest librostest-dev rosbash python3-rostopic python3-rosgraph python3-rospkg python3-genpy xvfb x11-apps imagemagick
  # test_depend: catkin_lint (test/deps/check_deps.py), ip for the two-host network-namespace race
  catkin-lint iproute2
  # test_depend: the sanitizer stage (scripts/sanitize.sh): clang, its ASan/UBSan/libFuzzer runtimes
  clang libclang-rt-14-dev
  # the Python package (python/, docs/python.md): pybind11 for drone_racing.core; venv for Gymnasium (scripts/python_env.sh)
  pybind11-dev python3-venv
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "[install_deps] all ${#PACKAGES[@]} packages present"
  exec bash "$(dirname "$0")/python_env.sh"  # then what Debian lacks (Gymnasium), in the clone's .venv
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "[install_deps] installing ${#missing[@]} missing packages: ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "[install_deps] done"
exec bash "$(dirname "$0")/python_env.sh"
