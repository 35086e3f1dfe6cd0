#!/usr/bin/env bash
# Long libFuzzer runs of the reader targets (docs/fuzzing.md): 1e7 executions
# per reader by default, with no wall-time limit.  Builds build-fuzz/ with
# clang (-DKO_FUZZ=ON) when needed, then runs tests/fuzz/run.sh, which prints
# executions, executions per second and coverage per target and exits 1 on a
# finding (the input under build-fuzz/fuzz-artifacts/).
#   bench/fuzz_long.sh [RUNS] [TARGET...]        e.g. bench/fuzz_long.sh 10000000 bdf
# Environment: KO_FUZZ_JOBS (default 2) parallel builds; KO_FUZZ_SECONDS
# (default 0: no limit) a wall-time cap per target.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
runs=${1:-10000000}
[ $# -gt 0 ] && shift
build=$top/build-fuzz
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKO_FUZZ=ON -DKO_MPI=OFF >/dev/null
fi
cmake --build "$build" -j "${KO_FUZZ_JOBS:-2}" --target fuzz >/dev/null
seconds=${KO_FUZZ_SECONDS:-0}
[ "$seconds" -gt 0 ] || seconds=0
exec "$top/tests/fuzz/run.sh" "$build" "$seconds" "$runs" "$@"
