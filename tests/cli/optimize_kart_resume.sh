#!/usr/bin/env bash
# ctest-labels: slow
# kartopt optimize on the kart model: objectives/smoke.yaml run through, then
# run again killed with SIGKILL mid-run and resumed: the same evaluation rows
# and the same best design bit for bit (the whole chain FEM -> condensation
# -> simulation is deterministic, so the replay holds on real problems).
set -euo pipefail
exe=$1
src=${KO_SOURCE_DIR:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$exe" optimize "$src/objectives/smoke.yaml" --out "$tmp/a" --quiet > /dev/null
"$exe" optimize "$src/objectives/smoke.yaml" --out "$tmp/k" --quiet > /dev/null 2>&1 &
pid=$!
i=0
while [ "$(stat -c %s "$tmp/k/run.sqlite-wal" 2>/dev/null || echo 0)" -lt 150000 ]; do
  sleep 0.05; i=$((i + 1))
  if [ $i -gt 6000 ]; then echo "the run wrote nothing"; kill -9 $pid; exit 1; fi
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
"$exe" optimize "$src/objectives/smoke.yaml" --out "$tmp/k" --quiet > /dev/null
python3 - "$tmp" <<'PY'
import json, sqlite3, sys
t = sys.argv[1]
def rows(d):
    return sqlite3.connect(d + "/run.sqlite").execute(
        "select sub, seq, phase, hex(x_bits), objective, penalised, hex(constraint_bits), "
        "metrics, feasible, status from evaluations order by sub, seq").fetchall()
a, k = json.load(open(t + "/a/summary.json")), json.load(open(t + "/k/summary.json"))
assert k["resumed"] and 0 < k["cached"] < 24, (k["resumed"], k["cached"])
assert rows(t + "/a") == rows(t + "/k"), "evaluation rows differ"
assert a["best_x_hex"] == k["best_x_hex"] and a["best"]["objective"] == k["best"]["objective"]
print("kart resume: %d evaluations replayed, best %s" % (k["cached"], k["best_x_hex"]))
PY
echo "optimize kart resume: ok"
