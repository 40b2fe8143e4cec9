# Sourced by the other scripts: paths and the ROS environment.
# The workspace lives in .ws/ inside the clone (git-ignored); src/drone_racing links back here.
DR_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"  # physical: never the workspace's link to it
DR_WS="${DR_WS:-$DR_ROOT/.ws}"
# Debian's ROS tools need Debian's python3 (with catkin_pkg) before any pyenv one.
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
export ROS_PYTHON_VERSION=3
# Loopback by default: unless the user chose a network identity (ROS_IP / ROS_HOSTNAME, e.g. for a
# two-host race), the master, roslaunch and every node's TCPROS listen on 127.0.0.1 only (README:
# "Network exposure"; roscpp's XML-RPC servers still bind all interfaces).
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ]; then
  export ROS_HOSTNAME=localhost ROS_IP=127.0.0.1
fi
