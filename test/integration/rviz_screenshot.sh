#!/bin/bash
# Screenshot a running race in rviz (config/race.rviz) on a private Xvfb display and check that the
# race's colours are in the 3-D view: green gate outlines, orange gate frames, the cyan long-horizon
# path and the yellow short-horizon path (counts of the trail's red/blue and the white reference are
# printed too).  Exit 0 if every required colour is found, 1 if not, 2 on usage/setup errors.
#
#   test/integration/rviz_screenshot.sh OUT.png [--wait MAX_S] [--require green,orange,cyan,yellow]
#                                       [--min-pixels N] [--no-true-gates] [--config FILE]
#   test/integration/rviz_screenshot.sh --check-only IMAGE.png [--require ...] [--min-pixels N]
#
# Needs the race's ROS master in the environment (ROS_MASTER_URI, the workspace sourced).
# By default the disabled "True gates (debug)" display is switched on in a temporary copy of the
# config, so green outlines are there even before perception has measured a gate.
set -u
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export PATH="/usr/bin:/bin:$PATH"

usage() { sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }

OUT="" CHECK_ONLY="" WAIT=60 REQUIRE="green,orange,cyan,yellow" MIN_PIXELS=20 TRUE_GATES=1
CONFIG="$ROOT/config/race.rviz"
while [ $# -gt 0 ]; do
  case "$1" in
    --wait) WAIT="$2"; shift 2 ;;
    --require) REQUIRE="$2"; shift 2 ;;
    --min-pixels) MIN_PIXELS="$2"; shift 2 ;;
    --no-true-gates) TRUE_GATES=0; shift ;;
    --config) CONFIG="$2"; shift 2 ;;
    --check-only) CHECK_ONLY="$2"; shift 2 ;;
    -h|--help) usage ;;
    -*) echo "rviz_screenshot: unknown option $1" >&2; usage ;;
    *) [ -z "$OUT" ] || usage; OUT="$1"; shift ;;
  esac
done

check_image() {  # $1 = png; prints pixel counts per colour class, returns 0/1
  /usr/bin/python3 - "$1" "$REQUIRE" "$MIN_PIXELS" <<'EOF'
import sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.image as mpimg
from matplotlib.colors import rgb_to_hsv

path, require, min_px = sys.argv[1], [c for c in sys.argv[2].split(",") if c], int(sys.argv[3])
img = mpimg.imread(path)[..., :3]
if img.dtype != np.float32 and img.dtype != np.float64:
    img = img / 255.0
rgb8 = np.round(img * 255).astype(int)
# The 3-D view is the big region of race.rviz's background colour (40, 40, 40): crop to its bounding
# box so the panels' icons and check marks do not count.
bg = np.all(np.abs(rgb8 - 40) <= 2, axis=2)
if bg.sum() < 0.1 * bg.size:
    print(f"rviz_screenshot: {path}: no 3-D view found (background (40,40,40) covers {bg.mean():.1%})")
    sys.exit(1)


def longest_run(flags, gap=6):
    """[start, end) of the longest run of True, bridging gaps of up to `gap` False (grid lines, paths)."""
    best, start, last = (0, 0), None, None
    for i, f in enumerate(flags):
        if f:
            if start is None or i - last > gap + 1:
                start = i
            last = i
            if last + 1 - start > best[1] - best[0]:
                best = (start, last + 1)
    return best


c0, c1 = longest_run(bg.mean(axis=0) > 0.3)
r0, r1 = longest_run(bg[:, c0:c1].mean(axis=1) > 0.3)
view = img[r0:r1, c0:c1]
hsv = rgb_to_hsv(view)
h, s, v = hsv[..., 0] * 360, hsv[..., 1], hsv[..., 2]
r, g, b = view[..., 0], view[..., 1], view[..., 2]
sat = (s > 0.45) & (v > 0.25)
classes = {
    "green": sat & (h > 95) & (h < 150),    # gate outlines: true (25,230,51), measured estimates (0,255,0)
    "orange": sat & (h > 12) & (h < 45),    # gate frames (230,128,25) a=0.5, waypoints (255,128,0)
    "yellow": sat & (h > 50) & (h < 70),    # short-horizon path (255,255,0)
    "cyan": sat & (h > 175) & (h < 205),    # long-horizon path (0,220,255)
    "trail_red": sat & ((h < 8) | (h > 330)),  # fast end of the trail, vehicle arrow (red)
    "trail_blue": sat & (h > 225) & (h < 330),  # slow end of the trail, blue..purple
    "white": (s < 0.1) & (v > 0.9),          # reference sphere
}
counts = {k: int(m.sum()) for k, m in classes.items()}
print(f"rviz_screenshot: {path}: 3-D view {c1 - c0}x{r1 - r0} px at ({c0}, {r0}); pixels per colour:")
ok = True
for k, n in counts.items():
    need = k in require
    good = n >= min_px
    ok &= good or not need
    print(f"  {k:<11} {n:7d}  {'required, ' + ('ok' if good else 'MISSING') if need else ''}")
unknown = [c for c in require if c not in classes]
if unknown:
    print(f"rviz_screenshot: unknown colour class(es) {unknown}; known: {list(classes)}")
    sys.exit(2)
print("rviz_screenshot: " + ("PASS" if ok else "FAIL"))
sys.exit(0 if ok else 1)
EOF
}

if [ -n "$CHECK_ONLY" ]; then
  [ -f "$CHECK_ONLY" ] || { echo "rviz_screenshot: no such image $CHECK_ONLY" >&2; exit 2; }
  check_image "$CHECK_ONLY"; exit $?
fi
[ -n "$OUT" ] || usage
[ -f "$CONFIG" ] || { echo "rviz_screenshot: no such config $CONFIG" >&2; exit 2; }
for tool in Xvfb rviz xwd convert rostopic; do
  command -v "$tool" >/dev/null || { echo "rviz_screenshot: $tool not found" >&2; exit 2; }
done
if ! timeout 10 rostopic list >/dev/null 2>&1; then
  echo "rviz_screenshot: no ROS master at ${ROS_MASTER_URI:-<unset>} (start the race first)" >&2; exit 2
fi

TMP="$(mktemp -d /tmp/rviz_screenshot.XXXXXX)"
XVFB_PID="" RVIZ_PID=""
cleanup() {
  [ -n "$RVIZ_PID" ] && kill "$RVIZ_PID" 2>/dev/null && wait "$RVIZ_PID" 2>/dev/null
  [ -n "$XVFB_PID" ] && kill "$XVFB_PID" 2>/dev/null && wait "$XVFB_PID" 2>/dev/null
  rm -rf "$TMP"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

DISP=""
for n in $(seq 90 199); do
  if [ ! -e "/tmp/.X11-unix/X$n" ] && [ ! -e "/tmp/.X$n-lock" ]; then DISP=":$n"; break; fi
done
[ -n "$DISP" ] || { echo "rviz_screenshot: no free X display in :90..:199" >&2; exit 2; }
Xvfb "$DISP" -screen 0 1280x800x24 -nolisten tcp >"$TMP/xvfb.log" 2>&1 &
XVFB_PID=$!
for _ in $(seq 50); do [ -e "/tmp/.X11-unix/X${DISP#:}" ] && break; sleep 0.1; done
kill -0 "$XVFB_PID" 2>/dev/null || { echo "rviz_screenshot: Xvfb $DISP failed:" >&2; cat "$TMP/xvfb.log" >&2; exit 2; }

CFG="$TMP/race.rviz"
/usr/bin/python3 - "$CONFIG" "$CFG" "$TRUE_GATES" <<'EOF' || exit 2
import sys
import yaml
src, dst, true_gates = sys.argv[1], sys.argv[2], sys.argv[3] == "1"
cfg = yaml.safe_load(open(src))
def walk(displays):
    for d in displays:
        if d.get("Name") == "True gates (debug)" and true_gates:
            d["Enabled"] = d["Value"] = True
        walk(d.get("Displays", []))
walk(cfg["Visualization Manager"]["Displays"])
cfg.setdefault("Preferences", {})["PromptSaveOnExit"] = False
yaml.safe_dump(cfg, open(dst, "w"), default_flow_style=False)
EOF

DISPLAY="$DISP" rviz -d "$CFG" >"$TMP/rviz.log" 2>&1 &
RVIZ_PID=$!
echo "rviz_screenshot: rviz on $DISP (pid $RVIZ_PID), screenshots until the colours are drawn (at most ${WAIT} s)"
# Waits for what it checks: a screenshot every second, until one has every required colour (the markers
# received and drawn) or --wait seconds have passed; the last screenshot is kept and judged.
mkdir -p "$(dirname "$OUT")"
deadline=$(( $(date +%s) + ${WAIT%.*} ))
while :; do
  sleep 1
  kill -0 "$RVIZ_PID" 2>/dev/null || { echo "rviz_screenshot: rviz exited:" >&2; tail -20 "$TMP/rviz.log" >&2; exit 1; }
  xwd -root -display "$DISP" | convert xwd:- "$OUT" || { echo "rviz_screenshot: screenshot failed" >&2; exit 1; }
  if check_image "$OUT" > "$TMP/check.log" 2>&1; then break; fi
  [ "$(date +%s)" -lt "$deadline" ] || break
done
echo "rviz_screenshot: wrote $OUT after $(( $(date +%s) - deadline + ${WAIT%.*} )) s"
check_image "$OUT"
