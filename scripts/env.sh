# Sourced by the other scripts: paths and the ROS environment.
# The workspace lives in .ws/ inside the clone (git-ignored); src/drone_racing links back here.
DR_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DR_WS="${DR_WS:-$DR_ROOT/.ws}"
# Debian's ROS tools need Debian's python3 (with catkin_pkg) before any pyenv one.
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
export ROS_PYTHON_VERSION=3
