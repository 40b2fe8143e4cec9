#!/usr/bin/env bash
# The realtime race under overload: N default races (pacing:=realtime, x1) beside `stress-ng --cpu 8 --vm 2`;
# per race the outcome, the lap, commands dropped as late (stamped in the past), the controller's fail-safe
# entries and the worst lag of a racing node behind the simulator (results.yaml nodes: max_lag).
#   bash scripts/overload.sh [N=20] [stress-ng args...]
set -uo pipefail
source "$(dirname "$0")/env.sh"
set +u; source "$DR_WS/devel/setup.bash"; set -u
export PATH=/usr/bin:$PATH ROS_LOG_DIR="${ROS_LOG_DIR:-/tmp/dr_overload_log}"
n="${1:-20}"; shift || true
stress=("$@"); [ ${#stress[@]} -gt 0 ] || stress=(--cpu 8 --vm 2)
tmp=$(mktemp -d)
stress-ng "${stress[@]}" --timeout $((n * 60)) > /dev/null 2>&1 &
spid=$!
trap 'kill $spid 2>/dev/null; rm -rf "$tmp"' EXIT
echo "run outcome lap late_commands failsafe_entries max_lag_s"
for i in $(seq 1 "$n"); do
  /usr/bin/python3 "$DR_ROOT/scripts/race_launch.py" drone_racing race.launch pacing:=realtime \
    results:="$tmp/r.yaml" > "$tmp/log" 2>&1
  /usr/bin/python3 - "$tmp/r.yaml" "$tmp/log" "$i" <<'PY'
import re, sys, yaml
try:
    r = yaml.safe_load(open(sys.argv[1]))
except Exception:
    r = {"outcome": "no-results"}
log = open(sys.argv[2], errors="replace").read()
lag = max([float(v.get("max_lag", 0)) for v in (r.get("nodes") or {}).values()] or [0.0])
print(sys.argv[3], r.get("outcome"), r.get("lap_time"), (r.get("commands") or {}).get("past", "-"),
      len(re.findall(r"controller_node: no (state|reference) on", log)), "%.3f" % lag)
PY
done
