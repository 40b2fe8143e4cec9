#!/usr/bin/env bash
# How fast the default race (AlphaPilot final course, seed 0, lockstep, headless) runs here, as sim seconds
# per wall second: the batch racer (whole process), the nodes as processes and the nodelets in one manager
# (from the bridge's first sim-time log line to its finish line). One run each, after a build.
#   bash scripts/race_speed.sh [seed] [manager threads ...]    (the nodelets once per thread count; default: race.launch's)
set -uo pipefail
source "$(dirname "$0")/env.sh"
set +u; source "$DR_WS/devel/setup.bash"; set -u
export PATH=/usr/bin:$PATH ROS_LOG_DIR="${ROS_LOG_DIR:-/tmp/dr_race_speed_log}"
seed="${1:-0}"
shift || true
threads=("$@")
tmp=$(mktemp -d)
start=$(date +%s.%N)
"$DR_WS/devel/lib/drone_racing/batch_racer" --seeds "$seed:$seed" --csv "$tmp/batch.csv" --quiet > /dev/null
end=$(date +%s.%N)
lap=$(/usr/bin/python3 -c "import csv; r=next(csv.DictReader(open('$tmp/batch.csv'))); print(r['lap_time'])")
/usr/bin/python3 -c "print('batch racer : lap %.3f s, %.1f x real time (sim %.2f s in %.2f s wall)' % ($lap, ($lap + 0.1) / ($end - $start), $lap + 0.1, $end - $start))"
runs=(false)
if [ ${#threads[@]} -eq 0 ]; then runs+=(true); else for n in "${threads[@]}"; do runs+=("true manager_threads:=$n"); done; fi
for run in "${runs[@]}"; do
  # shellcheck disable=SC2086  # the thread count's argument, if any
  /usr/bin/python3 "$DR_ROOT/scripts/race_launch.py" drone_racing race.launch seed:="$seed" nodelets:=$run \
    results:="$tmp/r.yaml" > "$tmp/log" 2>&1
  /usr/bin/python3 - "$tmp/log" "$run" <<'PY'
import re, sys
stamps = [(float(w), float(s)) for w, s in re.findall(r"\[ *INFO\] \[(\d+\.\d+), (\d+\.\d+)\]", open(sys.argv[1]).read())]
fin = re.search(r"\[ *INFO\] \[(\d+\.\d+), (\d+\.\d+)\]: \[race\] finished: (\w+).*lap time ([\d.]+)", open(sys.argv[1]).read())
if not fin or not stamps:
    sys.exit("no finished race in " + sys.argv[1])
w0, s0 = stamps[0]
w1, s1 = float(fin.group(1)), float(fin.group(2))
name = "processes   " if sys.argv[2] == "false" else "nodelets    " + sys.argv[2][5:]
print("%s: %s, lap %s s, %.1f x real time (sim %.2f s in %.2f s wall)" % (name, fin.group(3), fin.group(4),
      (s1 - s0) / (w1 - w0), s1 - s0, w1 - w0))
PY
done
rm -rf "$tmp"
