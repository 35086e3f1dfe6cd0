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
trap '[ "$pid" != 0 ] && kill -9 $pid 2>/dev/null; rm -rf "$tmp"' EXIT
pid=0
# evaluations in a database (the sqlite3 shell when there is one: polling
# through a python start-up per call is too slow for the loop below)
if command -v sqlite3 >/dev/null 2>&1; then
  count() { sqlite3 -readonly "$1" "select count(*) from evaluations" 2>/dev/null || echo 0; }
else
  count() { python3 -c "import sqlite3,sys; print(sqlite3.connect(sys.argv[1]).execute('select count(*) from evaluations').fetchone()[0])" "$1" 2>/dev/null || echo 0; }
fi

KO_TEST_DELAY_MS=5 "$helper" "$tmp/a.sqlite" "$tmp/b.sqlite" > "$tmp/run1.log" 2>&1 &
pid=$!
# wait until the sweep has written a good part, then kill it
for i in $(seq 1 600); do
  [ -f "$tmp/a.sqlite" ] && [ "$(count "$tmp/a.sqlite")" -ge 150 ] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.05
done
kill -9 $pid 2>/dev/null || true
wait $pid 2>/dev/null || true
n_killed=$(count "$tmp/a.sqlite")
echo "killed after $n_killed evaluations"
[ "$n_killed" -ge 150 ] || { echo "FAIL: too few evaluations before the kill"; exit 1; }
grep -q "MPI sweep on\|first database done" "$tmp/run1.log" &&
  { echo "FAIL: the sweep of a.sqlite finished before the kill"; exit 1; }
"$kartopt" pareto "$tmp/a.sqlite" --out "$tmp/killed" --json > "$tmp/killed.json"
# resume in the background and read the front while it is being written
rm -f "$tmp/b.sqlite" "$tmp/b.sqlite-wal" "$tmp/b.sqlite-shm"
KO_TEST_DELAY_MS=5 "$helper" "$tmp/a.sqlite" "$tmp/b.sqlite" > "$tmp/run2.log" 2>&1 &
pid=$!
for i in $(seq 1 600); do
  [ "$(count "$tmp/a.sqlite")" -ge $((n_killed + 100)) ] && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.05
done
"$kartopt" pareto "$tmp/a.sqlite" --out "$tmp/live" --json > "$tmp/live.json"
python3 - "$tmp" "$n_killed" <<'PY'
import json, sys
t, n = sys.argv[1], int(sys.argv[2])
live, killed = json.load(open(f"{t}/live.json")), json.load(open(f"{t}/killed.json"))
assert killed["evaluations"] == n and killed["front_size"] >= 1, killed["evaluations"]
assert live["evaluations"] >= n + 100 and live["front_size"] >= killed["front_size"]
print("front of the killed sweep:", killed["front_size"], "designs of", killed["evaluations"],
      "evaluations; while resuming:", live["front_size"], "of", live["evaluations"])
PY
wait $pid || { cat "$tmp/run2.log"; echo "FAIL: resumed sweep"; exit 1; }
pid=0
# the resumed sweep against a fresh one (the helper compares them too)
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
