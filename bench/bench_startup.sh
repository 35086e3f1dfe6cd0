#!/bin/sh
# Whole-process cost of short kartopt commands: CPU time (perf stat's
# task-clock, every thread of the process) and wall time, median of RUNS runs,
# the programs given run interleaved (A B C A B C ...) so that the machine's
# other load falls on all of them alike.  The last column of each row is the
# ratio of the first program's median to the last's.
#
#   bench/bench_startup.sh [-n RUNS] [KARTOPT[:SRCDIR] ...]   (default: build/kartopt)
#
# Each program reads the frames of SRCDIR (default: the current folder, run
# from the source folder), so that an older build reads the frame files of
# its own source tree (git archive COMMIT | tar -x -C SRCDIR).  Needs perf
# (linux-perf).  Prints figures only; nothing here is a test.
set -eu

runs=15
if [ "${1:-}" = "-n" ]; then
    runs=$2
    shift 2
fi
[ $# -gt 0 ] || set -- build/kartopt
for a in "$@"; do
    b=${a%%:*}
    [ -x "$b" ] || { echo "bench_startup: $b is not an executable" >&2; exit 2; }
done
command -v perf >/dev/null || { echo "bench_startup: perf not found" >&2; exit 2; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# name|arguments
cases='static paper-kart bench-left|static frames/paper-kart.yaml --case bench-left
static small twist|static tests/data/frames/small.yaml --case twist
static small (list cases)|static tests/data/frames/small.yaml
--help|--help'

# median of the numbers on stdin
median() {
    sort -g | awk '{ v[NR] = $1 } END {
        if (NR == 0) { print "nan"; exit }
        if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}

# the program of argument KARTOPT[:SRCDIR] as an absolute path, and its folder
prog() { echo "$(cd "$(dirname "${1%%:*}")" && pwd)/$(basename "${1%%:*}")"; }
srcdir() { case $1 in *:*) echo "${1#*:}" ;; *) echo . ;; esac; }

printf 'kartopt start-up: median of %d interleaved runs, CPU = task-clock of all threads\n' "$runs"
i=0
header=$(printf '%-26s' "case")
for a in "$@"; do
    i=$((i + 1))
    printf '  [%d] %s\n' "$i" "$a"
    header="$header$(printf '  %9s %9s' "[$i] CPU ms" "wall ms")"
done
[ $# -gt 1 ] && header="$header$(printf '  %6s %6s' "CPU x" "wall x")"
printf '%s\n' "$header"

echo "$cases" | while IFS='|' read -r name args; do
    for a in "$@"; do
        b=$(prog "$a")
        # shellcheck disable=SC2086
        (cd "$(srcdir "$a")" && "$b" $args >/dev/null 2>&1) ||
            { echo "bench_startup: '$a $args' failed (run it to see why)" >&2; exit 1; }
    done
    r=0
    while [ "$r" -lt "$runs" ]; do
        i=0
        for a in "$@"; do
            i=$((i + 1))
            b=$(prog "$a")
            d=$(srcdir "$a")
            # shellcheck disable=SC2086
            (cd "$d" && perf stat -x, -o "$tmp/stat" -e task-clock -- "$b" $args) \
                >/dev/null 2>&1 || true
            awk -F, '/task-clock/ { print $1 }' "$tmp/stat" >>"$tmp/cpu$i"
            # wall time of the same command without perf around it
            # shellcheck disable=SC2086
            (cd "$d" && t0=$(date +%s%N) && "$b" $args >/dev/null 2>&1
             t1=$(date +%s%N) && echo "$(( (t1 - t0) / 1000 ))") |
                awk '{ print $1 / 1000 }' >>"$tmp/wall$i"
        done
        r=$((r + 1))
    done
    printf '%-26s' "$name"
    i=0
    first_cpu=; first_wall=
    for a in "$@"; do
        i=$((i + 1))
        c=$(median <"$tmp/cpu$i")
        w=$(median <"$tmp/wall$i")
        [ -n "$first_cpu" ] || { first_cpu=$c; first_wall=$w; }
        printf '  %9.2f %9.2f' "$c" "$w"
        rm -f "$tmp/cpu$i" "$tmp/wall$i"
    done
    if [ $# -gt 1 ]; then
        printf '  %6.2f %6.2f' "$(echo "$first_cpu $c" | awk '{ print $1 / $2 }')" \
            "$(echo "$first_wall $w" | awk '{ print $1 / $2 }')"
    fi
    printf '\n'
done
