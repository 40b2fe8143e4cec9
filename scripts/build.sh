#!/usr/bin/env bash
# Builds drone_racing in a catkin workspace at .ws/ (Release). Arguments are make
# targets (default: all), e.g. `scripts/build.sh test_planning`.
set -uo pipefail
source "$(dirname "$0")/env.sh"
mkdir -p "$DR_WS/src"
ln -sfn "$DR_ROOT" "$DR_WS/src/drone_racing"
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
echo "[build] ok"
