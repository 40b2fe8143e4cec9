#!/usr/bin/env bash
# The lockstep repeatability check under load: N runs (default 20) of rostests (default: the ROS == batch
# races of seeds 0 and 3; or the TESTs given, in turn) while `stress-ng --cpu 2` loads both cores.
#   bash scripts/stress_lockstep.sh [N] [TEST ...]     e.g. bash scripts/stress_lockstep.sh 10 bag_complete Needs stress-ng
# (apt-get install stress-ng) and a built workspace (scripts/build.sh). Prints a line per run.
set -uo pipefail
source "$(dirname "$0")/env.sh"
set +u; source "$DR_WS/devel/setup.bash"; set -u
n="${1:-20}"
shift || true
tests=("$@")
[ ${#tests[@]} -eq 0 ] && tests=(race_matches_batch_seed3 race_matches_batch_seed0)
command -v stress-ng > /dev/null || { echo "stress-ng is not installed (apt-get install stress-ng)"; exit 1; }
stress-ng --cpu 2 --timeout 7200s > /dev/null 2>&1 &
hog=$!
trap 'kill $hog 2> /dev/null' EXIT
pass=0
for i in $(seq 1 "$n"); do
  t=${tests[$(( (i - 1) % ${#tests[@]} ))]}
  if rostest drone_racing "$t.test" > "${TMPDIR:-/tmp}/stress_lockstep_$i.log" 2>&1; then pass=$((pass + 1)); r=pass; else r=FAIL; fi
  echo "[stress] run $i/$n $t: $r ($pass passed)"
done
echo "[stress] $pass of $n passed under stress-ng --cpu 2"
[ "$pass" -eq "$n" ]
