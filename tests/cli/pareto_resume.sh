# A Pareto sweep killed with SIGKILL midway: `kartopt pareto` exports the
# front of the killed database (and of one that is being written), and the
# same sweep run again resumes it (cached evaluations replayed, no
# duplicates) and ends with exactly the front of an uninterrupted sweep.
# The sweep is the ZDT1 helper of tests/optim/test_pareto_mpi.c (singleton
# MPI path when MPI is built), slowed to 3 ms per evaluation.
set -euo pipefail
kartopt=$1
helper="$(dirname "$kartopt")/tests/optim_test_pareto_mpi"
tmp=$(mktemp -d)
trap 'kill -9 $pid 2>/dev/null || true; rm -rf "$tmp"' EXIT
export ASAN_OPTIONS=${ASAN_OPTIONS:-}:detect_leaks=0
pid=0
count() { python3 -c "import sqlite3,sys; print(sqlite3.connect(sys.argv[1]).execute('select count(*) from evaluations').fetchone()[0])" "$1"; }

KO_TEST_DELAY_MS=3 "$helper" "$tmp/a.sqlite" "$tmp/b.sqlite" > "$tmp/run1.log" 2>&1 &
pid=$!
# wait until the sweep has written a good part, then read it while it runs
for i in $(seq 1 200); do
  [ -f "$tmp/a.sqlite" ] && [ "$(count "$tmp/a.sqlite" 2>/dev/null || echo 0)" -ge 150 ] && break
  sleep 0.1
done
"$kartopt" pareto "$tmp/a.sqlite" --out "$tmp/live" --json > "$tmp/live.json"
kill -9 $pid; wait $pid 2>/dev/null || true
n_killed=$(count "$tmp/a.sqlite")
echo "killed after $n_killed evaluations"
[ "$n_killed" -ge 150 ] || { echo "FAIL: too few evaluations before the kill"; exit 1; }
grep -q "identical" "$tmp/run1.log" && { echo "FAIL: the sweep finished before the kill"; exit 1; }
"$kartopt" pareto "$tmp/a.sqlite" --out "$tmp/killed" --json > "$tmp/killed.json"
python3 - "$tmp" "$n_killed" <<'PY'
import json, sys
t, n = sys.argv[1], int(sys.argv[2])
live, killed = json.load(open(f"{t}/live.json")), json.load(open(f"{t}/killed.json"))
assert live["front_size"] >= 1 and killed["front_size"] >= live["front_size"] - 0
assert killed["evaluations"] == n and live["evaluations"] <= n, (live["evaluations"], n)
print("front of the running sweep:", live["front_size"], "designs of", live["evaluations"],
      "evaluations; of the killed one:", killed["front_size"], "of", killed["evaluations"])
PY
# resume: the same sweep again; the helper compares it with a fresh sweep
rm -f "$tmp/b.sqlite" "$tmp/b.sqlite-wal" "$tmp/b.sqlite-shm"
"$helper" "$tmp/a.sqlite" "$tmp/b.sqlite" > "$tmp/run2.log" 2>&1 || { cat "$tmp/run2.log"; exit 1; }
cat "$tmp/run2.log"
grep -q "identical" "$tmp/run2.log" || grep -q "built without MPI" "$tmp/run2.log"
"$kartopt" pareto "$tmp/a.sqlite" --out "$tmp/ra" --json > "$tmp/ra.json"
"$kartopt" pareto "$tmp/b.sqlite" --out "$tmp/rb" --json > "$tmp/rb.json"
python3 - "$tmp" <<'PY'
import json, sys, sqlite3
t = sys.argv[1]
a, b = json.load(open(f"{t}/ra.json")), json.load(open(f"{t}/rb.json"))
assert a["evaluations"] == b["evaluations"], (a["evaluations"], b["evaluations"])
assert a["front_size"] == b["front_size"] >= 10
assert [d["x_hex"] for d in a["designs"]] == [d["x_hex"] for d in b["designs"]]
# no evaluation twice: (run, sub, seq) is the primary key, and every run's
# sequence numbers are 0..n-1
db = sqlite3.connect(f"{t}/a.sqlite")
for run, n, mx in db.execute("select run_id, count(*), max(seq) from evaluations group by run_id, sub"):
    assert n == mx + 1, (run, n, mx)
print("resumed sweep = uninterrupted sweep:", a["front_size"], "designs,", a["evaluations"],
      "evaluations")
PY
