#!/usr/bin/env bash
# Timed libFuzzer runs of the reader targets (docs/fuzzing.md).
#   tests/fuzz/run.sh BUILD_DIR SECONDS [RUNS] [TARGET...]
# Runs each target (default: frame bdf problem maneuver) for SECONDS of wall
# time, or RUNS executions when RUNS > 0 (whichever ends first), with its
# dictionary, on a working corpus BUILD_DIR/fuzz-corpus/NAME seeded from the
# committed corpus tests/fuzz/corpus/NAME and the source tree's input files.
# KO_FUZZ_SEED (default 0: libFuzzer picks one) fixes the random seed, so
# that a run of RUNS executions from an empty working corpus repeats the
# same inputs on any machine; the seed used is printed either way.
# A crash, sanitizer report, leak, time-out (10 s per input) or memory blow-up
# (2 GB) stops the target, leaves the input under BUILD_DIR/fuzz-artifacts/,
# prints the sanitizer's report and the input (base64) so that a log is
# enough to reproduce it, and makes the script exit 1 after the others have
# run.  Prints one line per target: seed, executions, executions per second,
# cov and ft (libFuzzer's edge coverage and feature counts).
set -u
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:?usage: run.sh BUILD_DIR SECONDS [RUNS] [TARGET...]}
seconds=${2:?usage: run.sh BUILD_DIR SECONDS [RUNS] [TARGET...]}
runs=${3:-0}
[ "$runs" -gt 0 ] || runs=-1 # libFuzzer: -1 is no limit
shift 2; [ $# -gt 0 ] && shift
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(frame bdf problem maneuver)

seeds() {
  case $1 in
    frame) echo "$top/frames $top/tests/data/frames $top/tests/data/vehicle" ;;
    bdf) echo "$top/tests/data/bdf $top/tests/data/bdf/parts" ;;
    problem) echo "$top/objectives" ;;
    maneuver) echo "$top/objectives/maneuvers" ;;
  esac
}

# Longest input libFuzzer makes.  The BDF seeds include exported decks of
# the reference kart (57-129 kB): mutating them cost 5 times the executions
# of 8 kB inputs and reached less coverage in the same time (docs/fuzzing.md),
# so BDF inputs stop at 8 kB, which keeps the small exported decks whole;
# a deck's size limits are cases of the bad-input suite.
max_len() { case $1 in bdf) echo 8192 ;; *) echo 131072 ;; esac; }

# The targets write each input to a file (fuzz_util.h): on a memory file
# system when there is one, unless TMPDIR names another place.
if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi

fail=0
for t in "${targets[@]}"; do
  exe="$build/tests/fuzz/fuzz_$t"
  [ -x "$exe" ] || { echo "fuzz $t: no target $exe (build with -DKO_FUZZ=ON)"; fail=1; continue; }
  work="$build/fuzz-corpus/$t" art="$build/fuzz-artifacts/$t/" log="$build/fuzz-$t.log"
  mkdir -p "$work" "$art"
  # shellcheck disable=SC2046
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$exe" -max_total_time="$seconds" -runs="$runs" -seed="${KO_FUZZ_SEED:-0}" -timeout=10 \
    -rss_limit_mb=2048 -max_len="$(max_len "$t")" -print_final_stats=1 \
    -dict="$top/tests/fuzz/$t.dict" -artifact_prefix="$art" \
    "$work" "$top/tests/fuzz/corpus/$t" $(seeds "$t") >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1)
  seed=$(sed -n 's/^INFO: Seed: *//p' "$log" | head -1)
  if [ "$rc" -eq 72 ]; then # libFuzzer's -interrupted_exitcode: SIGINT or SIGTERM
    echo "fuzz $t: interrupted after ${execs:-?} executions, seed ${seed:-?}, ${cov:-cov ?} (no finding; log $log)"
    fail=1
  elif [ "$rc" -ne 0 ]; then
    echo "fuzz $t: FINDING (exit $rc) after ${execs:-?} executions, seed ${seed:-?}; input in $art, log $log"
    # the report from its first line, then the input as libFuzzer wrote it
    sed -n '/^==[0-9]*==ERROR\|runtime error\|^ALARM\|out-of-memory/,$p' "$log" |
      grep -v '^stat::' | head -80
    fail=1
  else
    echo "fuzz $t: seed ${seed:-?}, ${execs:-?} executions, ${speed:-?} exec/s, ${cov:-cov ?}, no finding"
  fi
done
exit $fail
