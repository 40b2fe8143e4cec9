#!/usr/bin/env bash
# The race command: installs what is missing, builds, flies the default race
# (AlphaPilot final course, seed 0 perturbation, geometric controller, lockstep,
# headless) through the full ROS node graph, and prints the result.
# Extra arguments go to roslaunch, e.g. `scripts/race.sh seed:=7 controller:=small_angle`.
set -uo pipefail
source "$(dirname "$0")/env.sh"
bash "$DR_ROOT/scripts/install_deps.sh" || exit 1
bash "$DR_ROOT/scripts/build.sh" || exit 1
set +u; source "$DR_WS/devel/setup.bash"; set -u
results="${DR_RESULTS:-$DR_ROOT/results/race_results.yaml}"
mkdir -p "$(dirname "$results")"
rm -f "$results"
export ROS_LOG_DIR="${ROS_LOG_DIR:-$DR_ROOT/results/ros_log}"
# A free port for this race's own master (never the default 11311 another ROS session may use).
port=$(python3 -c "import socket; s = socket.socket(); s.bind(('127.0.0.1', 0)); print(s.getsockname()[1])")
export ROS_MASTER_URI="http://localhost:$port"
echo "[race] roslaunch drone_racing race.launch results:=$results $* (master port $port)"
start=$(date +%s.%N)
roslaunch -p "$port" drone_racing race.launch results:="$results" "$@" 2>&1 \
  | grep --line-buffered -E "\[race\]|FATAL|ERROR" | sed -u 's/^\x1b\[[0-9;]*m//; s/\x1b\[0m$//'
end=$(date +%s.%N)
if [ ! -f "$results" ]; then
  echo "[race] no results file was written ($results): the race did not finish"
  exit 1
fi
echo "[race] wall time $(python3 -c "print(round($end - $start, 1))") s; results in $results:"
cat "$results"
# Exit status: 0 only for a completed race (a collision, a timeout or an interruption is a failure).
if ! grep -q "^outcome: completed" "$results"; then
  echo "[race] the race did not complete: $(grep -m1 '^outcome:' "$results" || echo 'no outcome')"
  exit 1
fi
