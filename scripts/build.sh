#!/usr/bin/env bash
# Builds drone_racing in a catkin workspace at .ws/ (Release). Arguments are make
# targets (default: all), e.g. `scripts/build.sh test_planning`.
set -uo pipefail
source "$(dirname "$0")/env.sh"
mkdir -p "$DR_WS/src"
ln -sfn "$DR_ROOT" "$DR_WS/src/drone_racing"
# The example of bringing one's own controller (a package of its own; catkin does not look inside packages).
ln -sfn "$DR_ROOT/examples/example_controller" "$DR_WS/src/drone_racing_example_controller"
cd "$DR_WS"
JOBS="${DR_JOBS:-2}"
log="$DR_WS/build.log"
echo "[build] catkin_make in $DR_WS (-j$JOBS) targets: ${*:-all} (log: $log)"
catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release \
  -DCATKIN_ENABLE_TESTING=ON -j"$JOBS" "$@" > "$log" 2>&1
rc=$?
grep -E "Linking|error:|warning:" "$log" | sed 's/^/  /' | tail -n 80
if [ $rc -ne 0 ]; then
  grep -E -B2 -A6 "error:|Error [0-9]|CMake Error" "$log" | head -n 120
  echo "[build] FAILED (full log: $log)"
  exit 1
fi
# catkin caches the environment for `make run_tests` (build/catkin_generated/setup_cached.sh) at the
# first configure, before devel/ holds the generated Python messages and libraries: on a fresh clone it
# has PYTHONPATH='' and the rostest nodes cannot import drone_racing.msg. Configure once more then.
if grep -q "^export PYTHONPATH=''" "$DR_WS/build/catkin_generated/setup_cached.sh" 2>/dev/null; then
  echo "[build] re-configuring so the cached test environment sees devel/"
  (cd "$DR_WS/build" && cmake . > /dev/null) || { echo "[build] FAILED (re-configure)"; exit 1; }
fi
echo "[build] ok"
