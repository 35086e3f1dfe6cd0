# The MPI split of a Pareto sweep with 2 ranks on localhost: the merged
# front must equal the single-process one, design for design and bit for bit
# (checked by the helper on rank 0 and again here through `kartopt pareto
# --json`).  Skips cleanly (exit 0 with a note) when MPI is absent.
set -euo pipefail
kartopt=$1
helper="$(dirname "$kartopt")/tests/optim_test_pareto_mpi"
if ! command -v mpirun >/dev/null 2>&1; then
  echo "SKIP: mpirun not found (apt-get install openmpi-bin libopenmpi-dev)"; exit 0
fi
if [ ! -x "$helper" ]; then echo "FAIL: helper $helper missing"; exit 1; fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Open MPI holds its allocations for the process life: no leak reports
export ASAN_OPTIONS=${ASAN_OPTIONS:-}:detect_leaks=0
export OMPI_MCA_rmaps_base_oversubscribe=1
out=$(mpirun --allow-run-as-root --oversubscribe -np 2 "$helper" "$tmp/mpi.sqlite" "$tmp/single.sqlite" 2>&1) || {
  echo "$out"
  if echo "$out" | grep -q "built without MPI"; then echo "SKIP: built without MPI"; exit 0; fi
  echo "FAIL: mpirun"; exit 1; }
echo "$out"
if echo "$out" | grep -q "built without MPI"; then echo "SKIP: built without MPI"; exit 0; fi
echo "$out" | grep -q "MPI sweep on 2 rank(s)" || { echo "FAIL: not 2 ranks"; exit 1; }
echo "$out" | grep -q "identical" || { echo "FAIL: fronts differ"; exit 1; }
[ ! -e "$tmp/mpi.sqlite.rank1" ] || { echo "FAIL: rank database not merged away"; exit 1; }
"$kartopt" pareto "$tmp/mpi.sqlite" --out "$tmp/out-mpi" --json > "$tmp/mpi.json"
"$kartopt" pareto "$tmp/single.sqlite" --out "$tmp/out-single" --json > "$tmp/single.json"
python3 - "$tmp/mpi.json" "$tmp/single.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
assert a["front_size"] == b["front_size"] >= 10, (a["front_size"], b["front_size"])
assert a["evaluations"] == b["evaluations"], (a["evaluations"], b["evaluations"])
for da, db in zip(a["designs"], b["designs"]):
    assert da["x_hex"] == db["x_hex"], (da, db)
    assert da["objectives"] == db["objectives"]
    assert da["subproblem"] == db["subproblem"] and da["seq"] == db["seq"]
assert a["hypervolume_normalised"] == b["hypervolume_normalised"]
# ZDT1: every feasible point lies on or above f2 = 1 - sqrt(f1)
for d in a["designs"]:
    f1, f2 = d["objectives"]["f1"], d["objectives"]["f2"]
    assert f2 >= 1 - f1 ** 0.5 - 1e-9, d  # JSON on stdout carries ~12 digits
print("merged MPI front = single-process front:", a["front_size"], "designs, HV",
      a["hypervolume_normalised"])
PY
