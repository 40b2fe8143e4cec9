#!/usr/bin/env bash
# The test command: installs what is missing, builds, then runs every test (gtest units without a
# master, the dependency check, the Python tests of the tools and campaigns, then the rostest
# integration races) and prints "N passed, N failed". Exit code 0 only if everything passed.
#   scripts/test.sh [--sanitize | --no-sanitize]
# --sanitize adds the sanitizer stage (scripts/sanitize.sh: ASan + UBSan build of the core, its gtest
# units, a few batch races and a short run of each fuzz target); it is on by default when CI=true
# (CI and ../shared/tools/fresh_check.sh) and off otherwise.
set -uo pipefail
source "$(dirname "$0")/env.sh"
sanitize=0
[ "${CI:-}" = "true" ] && sanitize=1
for a in "$@"; do
  case "$a" in
    --sanitize) sanitize=1 ;;
    --no-sanitize) sanitize=0 ;;
    *) echo "usage: scripts/test.sh [--sanitize | --no-sanitize]"; exit 2 ;;
  esac
done
bash "$DR_ROOT/scripts/install_deps.sh" || exit 1
bash "$DR_ROOT/scripts/build.sh" || exit 1
bash "$DR_ROOT/scripts/build.sh" tests || exit 1
bash "$DR_ROOT/scripts/build.sh" install || exit 1  # the install space test/integration/install_space.test races from
set +u; source "$DR_WS/devel/setup.bash"; set -u
results="$DR_WS/build/test_results/drone_racing"
rm -rf "$results"
cd "$DR_WS/build"
san_pid=""
if [ "$sanitize" -eq 1 ]; then
  # The sanitizer build (7 of its 11 minutes) runs niced beside the plain tests, which leave a core
  # idle much of the time (master start-up, lockstep waits); the race rostests passed beside it in the
  # bare-machine check (README). Its output is held until the tests end.
  nice -n 10 bash "$DR_ROOT/scripts/sanitize.sh" --build-only > "$DR_WS/sanitize_build.out" 2>&1 &
  san_pid=$!
fi
echo "[test] running unit and integration tests (results in $results)"
start=$(date +%s)
make -j1 run_tests 2>&1 | grep -E "^\[ *(RUN|OK|FAILED|PASSED) |^\[ROSTEST\]|^\[Testcase|FAILURE|Error|^SUMMARY|^ \* RESULT|^\[drone_racing|^\[deps\].*FAILED|^(FAIL|ERROR):" | grep -v "^\[       OK \]" || true
echo "[test] wall time $(( $(date +%s) - start )) s"
if [ "$sanitize" -eq 1 ]; then
  s0=$(date +%s)
  wait "$san_pid"
  cat "$DR_WS/sanitize_build.out"
  echo "[test] sanitizer build waited for $(( $(date +%s) - s0 )) s after the tests"
  bash "$DR_ROOT/scripts/sanitize.sh" "$results/sanitize"
  echo "[test] sanitizer stage wall time $(( $(date +%s) - s0 )) s"
fi
python3 "$DR_ROOT/scripts/summarize_tests.py" "$results"
