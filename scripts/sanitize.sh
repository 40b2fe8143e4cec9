#!/usr/bin/env bash
# The sanitizer stage of the test command (scripts/test.sh --sanitize; on by default in CI): builds the
# ROS-free core with AddressSanitizer + UndefinedBehaviorSanitizer (-fno-sanitize-recover, clang if
# installed, else g++) from test/sanitize/CMakeLists.txt and the nodelets with ThreadSanitizer from
# test/sanitize/tsan/ (after the workspace's build: they link its core), then runs one nodelet race under
# TSan (8 manager threads, the slalom course, race_nodelets.test), every gtest unit
# (but the statistical ones listed in SLOW, which repeat the same code paths over many races and run
# un-sanitized in the gtest stage: 410 of the 470 s the sanitized units took), a few batch races,
# and with clang each libFuzzer target of test/fuzz/ for FUZZ_SECONDS (default 20) from its corpus
# (test/fuzz/corpus/<target>; new inputs go to a scratch copy, not into the repository).
# JUnit XML per step into RESULTS_DIR (default .ws/sanitize/results); exit 0 only if all are clean.
#   scripts/sanitize.sh [--build-only] [RESULTS_DIR]
# --build-only: just the build (scripts/test.sh runs it, niced, beside the plain test stage; the later
# full call then finds it up to date).
set -uo pipefail
source "$(dirname "$0")/env.sh"
build_only=0
[ "${1:-}" = "--build-only" ] && { build_only=1; shift; }
out="${1:-$DR_WS/sanitize/results}"
build="$DR_WS/sanitize/build"
FUZZ_SECONDS="${FUZZ_SECONDS:-20}"
mkdir -p "$out" "$build"
CXX=g++
command -v clang++ >/dev/null && CXX=clang++
log="$build/build.log"
echo "[sanitize] ASan + UBSan build of the core with $CXX in $build (log: $log)"
if ! { cmake -S "$DR_ROOT/test/sanitize" -B "$build" -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_BUILD_TYPE=None \
       && make -C "$build" -j"${DR_JOBS:-2}"; } > "$log" 2>&1; then
  grep -E -A5 "error|Error" "$log" | head -40
  echo "[sanitize] FAILED to build (log: $log)"
  exit 1
fi
# The nodelets under ThreadSanitizer (test/sanitize/tsan/CMakeLists.txt): g++, whose runtime the manager preloads.
tsan="$DR_WS/sanitize/tsan"
echo "[sanitize] TSan build of the nodelets with g++ in $tsan (log: $tsan.log)"
if ! { cmake -S "$DR_ROOT/test/sanitize/tsan" -B "$tsan" -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=None \
       -DPYTHON_EXECUTABLE=/usr/bin/python3 -DDR_WS="$DR_WS" && make -C "$tsan" -j"${DR_JOBS:-2}"; } > "$tsan.log" 2>&1; then
  grep -E -A5 "error|Error" "$tsan.log" | head -40
  echo "[sanitize] FAILED to build the TSan nodelets (log: $tsan.log; the workspace must be built first)"
  exit 1
fi
[ "$build_only" -eq 1 ] && { echo "[sanitize] build done"; exit 0; }
export ASAN_OPTIONS="detect_leaks=1:exitcode=86:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

junit() {  # name, ok (0/1), message file
  local name="$1" ok="$2" msg="$3"
  {
    echo "<testsuite name=\"sanitize\" tests=\"1\" failures=\"$((1 - ok))\" errors=\"0\">"
    echo "  <testcase classname=\"sanitize\" name=\"$name\">"
    if [ "$ok" -eq 0 ]; then
      echo "    <failure message=\"$name: see the log\"><![CDATA["
      tail -n 60 "$msg" | sed 's/]]>/]] >/g'
      echo "]]></failure>"
    fi
    echo "  </testcase>"
    echo "</testsuite>"
  } > "$out/sanitize_$name.xml"
  [ "$ok" -eq 1 ] && echo "[sanitize] $name: clean" || echo "[sanitize] $name: FAILED ($msg)"
}
clean_run() {  # log file: no sanitizer report in it
  ! grep -qE "ERROR: (Address|Leak)Sanitizer|runtime error:|fuzz property violated" "$1"
}

# Statistical tests: many races or Monte-Carlo runs of code that the remaining sanitized units and
# the batch races below already exercise (every course, EKF, VIO, perception, the race loop).
SLOW="Race.EveryLibraryCourseIsFlownWithEveryGateAndLap:Race.NominalRacerFailsWithoutPerceptionOnAPerturbedCourse"
SLOW="$SLOW:Ekf.NeesWithinChiSquareBounds:Ekf.ProcessNoiseThatTheAccelerometerSeesIsNotAddedTwice"
SLOW="$SLOW:Vio.MislabelledMarkersAreGatedOut:Vio.ConsistentAndAccurateAmongFixedAndPerturbedGates"
status=0
for t in "$build"/test_*; do
  [ -f "$t" ] && [ -x "$t" ] || continue  # not the logs beside them
  name=$(basename "$t")
  "$t" --gtest_filter="-$SLOW" --gtest_output="xml:$out/sanitized_$name.xml" > "$build/$name.log" 2>&1
  rc=$?
  if [ $rc -ne 0 ] || ! clean_run "$build/$name.log"; then
    echo "[sanitize] $name: exit $rc"; grep -E -m5 "Sanitizer|runtime error|FAILED" "$build/$name.log"; status=1
    clean_run "$build/$name.log" || junit "$name" 0 "$build/$name.log"
  else
    echo "[sanitize] $name: clean"
  fi
done

for est in pose_differencing:0:3 vio:0:1; do  # estimator:seeds
  name="batch_races_${est%%:*}"
  "$build/batch_racer" --estimator "${est%%:*}" --seeds "${est#*:}" --jobs 2 --quiet > "$build/$name.log" 2>&1
  rc=$?
  if { [ $rc -eq 0 ] || [ $rc -eq 3 ]; } && clean_run "$build/$name.log"; then
    junit "$name" 1 "$build/$name.log"; grep -E "^summary|^lap time" "$build/$name.log" | sed 's/^/[sanitize]   /'
  else
    junit "$name" 0 "$build/$name.log"; status=1
  fi
done

# The nodelet race with 8 manager threads, the manager under ThreadSanitizer: the short slalom course, the
# batch racer's race to the last gate time, no report (test/sanitize/tsan.supp: ROS's uninstrumented atomics).
name=tsan_nodelet_race
rm -f "$build"/tsan.*
opts="log_path=$build/tsan:suppressions=$DR_ROOT/test/sanitize/tsan.supp:ignore_noninstrumented_modules=1"
command -v llvm-symbolizer > /dev/null && opts="$opts:external_symbolizer_path=$(command -v llvm-symbolizer)"
preload="$(g++ -print-file-name=libtsan.so):$DR_WS/devel/lib/libdr_loopback.so"
(
  set +u; source "$DR_WS/devel/setup.bash"; set -u
  export CMAKE_PREFIX_PATH="$tsan/prefix:$CMAKE_PREFIX_PATH" ROS_LOG_DIR="$build/ros_log"  # the TSan plugin library first
  rostest drone_racing race_nodelets.test manager_threads:=8 course:="$DR_ROOT/config/courses/slalom.yaml" \
    manager_prefix:="env LD_PRELOAD=$preload TSAN_OPTIONS=$opts"
) > "$build/$name.log" 2>&1
rc=$?
cat "$build"/tsan.* >> "$build/$name.log" 2>/dev/null
if [ $rc -eq 0 ] && ! grep -q "WARNING: ThreadSanitizer" "$build/$name.log"; then
  junit "$name" 1 "$build/$name.log"; grep -oE "\[race\] finished: [^,]*, [^,]*, lap time [0-9.]+ s" "$build/$name.log" | sed 's/^/[sanitize]   /'
else
  junit "$name" 0 "$build/$name.log"; status=1
  grep -E "SUMMARY: ThreadSanitizer|FAILURE|AssertionError" "$build/$name.log" | head -10 | sed 's/^/[sanitize]   /'
fi

for f in "$build"/fuzz_*; do
  [ -x "$f" ] || continue
  name=$(basename "$f")
  corpus="$DR_ROOT/test/fuzz/corpus/$name"
  scratch="$build/corpus_$name"
  rm -rf "$scratch"; mkdir -p "$scratch" "$build/artifacts"
  "$f" -max_total_time="$FUZZ_SECONDS" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$build/artifacts/$name-" "$scratch" "$corpus" > "$build/$name.log" 2>&1
  rc=$?
  runs=$(grep -m1 -oE "stat::number_of_executed_units: *[0-9]+" "$build/$name.log" | grep -oE "[0-9]+$")
  if [ $rc -eq 0 ] && clean_run "$build/$name.log"; then
    junit "$name" 1 "$build/$name.log"; echo "[sanitize]   $name: ${runs:-?} inputs in ${FUZZ_SECONDS} s"
  else
    junit "$name" 0 "$build/$name.log"; status=1
    ls "$build/artifacts/$name-"* 2>/dev/null | sed 's/^/[sanitize]   crash input: /'
  fi
done
exit $status
