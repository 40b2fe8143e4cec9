#!/usr/bin/env bash
# The Python packages Debian 12 lacks (python/requirements.txt: Gymnasium) in a virtual environment at .venv in
# the clone (git-ignored), made with Debian's python3 and its site packages (numpy, yaml, rospy, ... stay
# Debian's), the way Debian wants pip used (PEP 668: never into the system). Idempotent: nothing is fetched when
# every pinned version is there. Called by scripts/install_deps.sh; the tests and docs/python.md use .venv/bin/python3.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"
VENV="${DR_VENV:-$ROOT/.venv}"
REQ="$ROOT/python/requirements.txt"
satisfied() {
  "$VENV/bin/python3" - "$REQ" <<'PY' 2>/dev/null
import importlib.metadata as m, sys
for line in open(sys.argv[1]):
    line = line.split("#")[0].strip()
    if line:
        name, version = line.split("==")
        if m.version(name) != version:
            sys.exit(1)
PY
}
if [ -x "$VENV/bin/python3" ] && satisfied; then
  echo "[python_env] $VENV has python/requirements.txt"
  exit 0
fi
[ -x "$VENV/bin/python3" ] || /usr/bin/python3 -m venv --system-site-packages "$VENV"
echo "[python_env] installing python/requirements.txt into $VENV"
"$VENV/bin/python3" -m pip install -q --disable-pip-version-check -r "$REQ"
satisfied || { echo "[python_env] FAILED: $VENV does not have python/requirements.txt's versions"; exit 1; }
echo "[python_env] done"
