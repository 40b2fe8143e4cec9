#!/usr/bin/env bash
# The race command: installs what is missing, builds, flies the default race
# (AlphaPilot final course, seed 0 perturbation, geometric controller, lockstep,
# headless) through the full ROS node graph, and prints the result.
# Extra arguments go to the launch, e.g. `scripts/race.sh seed:=7 controller:=small_angle`.
# From an install space (`rosrun drone_racing race.sh`, after sourcing install/setup.bash) it flies the
# installed package and skips the install and build steps.
# Exit status: 0 only for a completed race (a collision, a timeout, an interruption or a node that died
# is a failure).
set -uo pipefail
source "$(dirname "$0")/env.sh"
if [ -f "$DR_ROOT/package.xml" ] && [ -f "$DR_ROOT/scripts/install_deps.sh" ]; then  # a source clone
  bash "$DR_ROOT/scripts/install_deps.sh" || exit 1
  bash "$DR_ROOT/scripts/build.sh" || exit 1
  set +u; source "$DR_WS/devel/setup.bash"; set -u
  results="${DR_RESULTS:-$DR_ROOT/results/race_results.yaml}"
  export ROS_LOG_DIR="${ROS_LOG_DIR:-$DR_ROOT/results/ros_log}"
else
  results="${DR_RESULTS:-$HOME/.ros/race_results.yaml}"
fi
mkdir -p "$(dirname "$results")"
rm -f "$results"
# scripts/race_launch.py: its own master on a free port (never the default 11311 another ROS session may
# use), every socket on loopback, and a non-zero status when a node dies (a config error, a crash).
echo "[race] race_launch.py drone_racing race.launch results:=$results $*"
start=$(date +%s.%N)
/usr/bin/python3 "$(dirname "$0")/race_launch.py" drone_racing race.launch results:="$results" "$@" 2>&1 \
  | grep --line-buffered -E "\[race\]|\[launch\]|FATAL|ERROR" | sed -u 's/^\x1b\[[0-9;]*m//; s/\x1b\[0m$//'
launch_rc=${PIPESTATUS[0]}
end=$(date +%s.%N)
if [ ! -f "$results" ]; then
  echo "[race] no results file was written ($results): the race did not finish (launch exit code $launch_rc)"
  exit 1
fi
echo "[race] wall time $(python3 -c "print(round($end - $start, 1))") s; results in $results:"
cat "$results"
if ! grep -q "^outcome: completed" "$results"; then
  echo "[race] the race did not complete: $(grep -m1 '^outcome:' "$results" || echo 'no outcome')"
  exit 1
fi
if [ "$launch_rc" -ne 0 ]; then
  echo "[race] a node ended with an error (launch exit code $launch_rc)"
  exit 1
fi
