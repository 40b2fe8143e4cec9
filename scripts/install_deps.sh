#!/usr/bin/env bash
# Installs every Debian package drone_racing needs (by name, from Debian's archive
# only). Idempotent: it checks what is installed and installs only what is missing.
# Used by the README commands, .ci/run and docker/Dockerfile alike.
set -euo pipefail

PACKAGES=(
  # build
  build-essential cmake git
  # ROS 1 (Debian's own packages)
  ros-core-dev ros-message-generation catkin python3-catkin-pkg
  libtf2-ros-dev libtf2-eigen-dev libtf2-geometry-msgs-dev
  libnav-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev libvisualization-msgs-dev
  libstd-msgs-dev libros-rosgraph-msgs-dev libdiagnostic-msgs-dev libdynamic-reconfigure-config-init-mutex-dev
  python3-dynamic-reconfigure librosbag-dev
  python3-rostest python3-roslaunch rosbash python3-rosbag python3-rospy python3-yaml
  # math, vision, config, tests, benchmarks
  libeigen3-dev libopencv-dev libceres-dev libyaml-cpp-dev libgtest-dev libbenchmark-dev
  # rviz, headless display, screenshots, plots
  rviz librviz-dev xvfb x11-apps imagemagick python3-matplotlib python3-numpy
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "[install_deps] all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "[install_deps] installing ${#missing[@]} missing packages: ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "[install_deps] done"
