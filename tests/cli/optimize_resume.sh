#!/usr/bin/env bash
# kartopt optimize: same seed gives the same database; a run killed with
# SIGKILL at an arbitrary evaluation, then resumed, ends with the same best
# design bit for bit and the same evaluation rows (none lost, none doubled)
# as an uninterrupted run; SIGINT stops cleanly with the best so far.
set -euo pipefail
exe=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/p.yaml" <<'YAML'
name: resume-test
model: analytic
function: nlopt_tutorial
delay_ms: 5
variables:
  - {name: x1, lower: 0, upper: 1, start: 0.5}
  - {name: x2, lower: 0, upper: 1, start: 0.9}
algorithm: {name: GN_ISRES, maxeval: 200, seed: 11}
YAML

# One python helper (python starts slowly on a loaded machine):
#   check.py count DB               number of evaluation rows
#   check.py same REF DIR [CACHED]  DIR's rows and best design equal REF's
#   check.py first DIR              the reference run's own checks
cat > "$tmp/check.py" <<'PY'
import json, sqlite3, sys
def rows(d):
    db = sqlite3.connect(d + "/run.sqlite")
    return list(db.execute("select sub, seq, phase, hex(x_bits), objective, penalised, "
                           "hex(constraint_bits), metrics, feasible, status from evaluations "
                           "order by run_id, sub, seq"))
mode = sys.argv[1]
if mode == "count":
    print(sqlite3.connect(sys.argv[2]).execute("select count(*) from evaluations").fetchone()[0])
elif mode == "first":
    d = json.load(open(sys.argv[2] + "/summary.json"))
    b = d["best"]
    assert d["evaluations"] == 200 and not d["interrupted"] and not d["resumed"], d
    assert len(rows(sys.argv[2])) == 200
    # feasible, and no better than the known optimum 0.5443311
    assert b["objective"] >= 0.5443310539 * (1 - 1e-9), b
    assert b["objective"] < 0.8, b
    assert all(v <= 1e-9 for v in b["constraints"].values()), b
elif mode == "same":
    ref = json.load(open(sys.argv[2] + "/summary.json"))
    got = json.load(open(sys.argv[3] + "/summary.json"))
    assert rows(sys.argv[2]) == rows(sys.argv[3]), "evaluation rows differ"
    assert got["best_x_hex"] == ref["best_x_hex"], (got["best_x_hex"], ref["best_x_hex"])
    assert got["best"]["evaluation"] == ref["best"]["evaluation"]
    assert got["best"]["objective"] == ref["best"]["objective"]
    assert got["evaluations"] == ref["evaluations"] and not got["interrupted"]
    if len(sys.argv) > 4:
        assert got["resumed"] and got["cached"] == int(sys.argv[4]), (got["cached"], sys.argv[4])
elif mode == "interrupted":
    d = json.load(open(sys.argv[2] + "/summary.json"))
    assert d["interrupted"], d
    st = sqlite3.connect(sys.argv[2] + "/run.sqlite").execute("select status from runs").fetchone()[0]
    assert st == "interrupted", st
elif mode == "newrun":
    d = json.load(open(sys.argv[2] + "/summary.json"))
    assert not d["resumed"] and d["cached"] == 0, d
    n = sqlite3.connect(sys.argv[2] + "/run.sqlite").execute("select count(*) from runs").fetchone()[0]
    assert n == 2, n
PY
check() { python3 "$tmp/check.py" "$@"; }
# waits until the run's write-ahead log holds at least $2 bytes (each
# evaluation appends a page or two), so the kill lands mid-run however slow
# the build (sanitizers) or the machine is
wait_wal() {
  local f=$1/run.sqlite-wal i=0
  while [ "$(stat -c %s "$f" 2>/dev/null || echo 0)" -lt "$2" ]; do
    sleep 0.05; i=$((i + 1))
    if [ $i -gt 1200 ]; then echo "the run did not write $2 bytes of log"; exit 1; fi
  done
}

# 1. two uninterrupted runs with the same seed: identical rows
"$exe" optimize "$tmp/p.yaml" --out "$tmp/a" --quiet > /dev/null
"$exe" optimize "$tmp/p.yaml" --out "$tmp/b" --quiet > /dev/null
check first "$tmp/a"
check same "$tmp/a" "$tmp/b"

# 2. SIGKILL at an arbitrary moment, then resume (twice, at different moments)
for bytes in 120000 400000; do
  rm -rf "$tmp/k"
  "$exe" optimize "$tmp/p.yaml" --out "$tmp/k" --quiet > /dev/null 2>&1 &
  pid=$!
  wait_wal "$tmp/k" "$bytes"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  n=$(check count "$tmp/k/run.sqlite")
  echo "killed after $n evaluations"
  test "$n" -gt 0 && test "$n" -lt 200
  "$exe" optimize "$tmp/p.yaml" --out "$tmp/k" --quiet > /dev/null
  check same "$tmp/a" "$tmp/k" "$n"
done

# 3. SIGINT: clean stop, best so far reported, exit 1; then resume to the end
rm -rf "$tmp/i"
set +e
"$exe" optimize "$tmp/p.yaml" --out "$tmp/i" > "$tmp/i.out" 2> "$tmp/i.err" &
pid=$!
wait_wal "$tmp/i" 200000
kill -INT "$pid"
wait "$pid"
rc=$?
set -e
test "$rc" -eq 1
grep -q "interrupted" "$tmp/i.err"
grep -q "^best analytic" "$tmp/i.out"
check interrupted "$tmp/i"
"$exe" optimize "$tmp/p.yaml" --out "$tmp/i" --quiet > /dev/null
check same "$tmp/a" "$tmp/i"

# 4. a changed problem is a new run in the same database, never a mix
sed 's/seed: 11/seed: 12/' "$tmp/p.yaml" > "$tmp/p2.yaml"
"$exe" optimize "$tmp/p2.yaml" --out "$tmp/a" --quiet > /dev/null
check newrun "$tmp/a"
echo "optimize resume: ok"
