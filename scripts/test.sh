#!/usr/bin/env bash
# The test command: installs what is missing, builds, then runs every test
# (gtest units without a master, then rostest integration races) and prints
# "N passed, N failed". Exit code 0 only if everything passed.
set -uo pipefail
source "$(dirname "$0")/env.sh"
bash "$DR_ROOT/scripts/install_deps.sh" || exit 1
bash "$DR_ROOT/scripts/build.sh" || exit 1
bash "$DR_ROOT/scripts/build.sh" tests || exit 1
set +u; source "$DR_WS/devel/setup.bash"; set -u
results="$DR_WS/build/test_results/drone_racing"
rm -rf "$results"
cd "$DR_WS/build"
echo "[test] running unit and integration tests (results in $results)"
start=$(date +%s)
make -j1 run_tests 2>&1 | grep -E "^\[ *(RUN|OK|FAILED|PASSED) |^\[ROSTEST\]|^\[Testcase|FAILURE|Error|^SUMMARY|^ \* RESULT|^\[drone_racing" | grep -v "^\[       OK \]" || true
echo "[test] wall time $(( $(date +%s) - start )) s"
python3 "$DR_ROOT/scripts/summarize_tests.py" "$results"
