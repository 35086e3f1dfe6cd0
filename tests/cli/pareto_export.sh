# kartopt pareto on a sweep database (ZDT1, written by the test helper):
# pareto.csv has one row per front design with the JSON's values, the front
# is non-dominated and on or above the exact ZDT1 front, the knee is a front
# design, the PNG is a real image; --objectives reads the same front from
# metric names; --merge into a new database gives the same front, a second
# merge adds nothing; bad input names the file and exits 2.
set -euo pipefail
kartopt=$1
helper="$(dirname "$kartopt")/tests/optim_test_pareto_mpi"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$helper" "$tmp/a.sqlite" "$tmp/b.sqlite" > "$tmp/helper.log" 2>&1 || { cat "$tmp/helper.log"; exit 1; }

"$kartopt" pareto "$tmp/a.sqlite" --out "$tmp/out" --json > "$tmp/a.json"
"$kartopt" pareto "$tmp/a.sqlite" --objectives f1,f2 --out "$tmp/out2" --json > "$tmp/a2.json"
"$kartopt" pareto "$tmp/a.sqlite" --out "$tmp/out3" > "$tmp/a.txt"
grep -q "non-dominated designs" "$tmp/a.txt"
python3 - "$tmp" <<'PY'
import csv, json, sys, os
t = sys.argv[1]
a = json.load(open(f"{t}/a.json")); a2 = json.load(open(f"{t}/a2.json"))
n = a["front_size"]
assert n >= 10 and n == len(a["designs"]), n
assert a["objectives"][0]["name"] == "f1" and a["objectives"][1]["sense"] == "min"
# CSV: header, units, then one row per design with the same numbers
rows = list(csv.reader(open(f"{t}/out/pareto.csv")))
hdr, units, data = rows[0], rows[1], rows[2:]
assert len(data) == n, (len(data), n)
i1, i2 = hdr.index("objective.f1"), hdr.index("objective.f2")
full = json.load(open(f"{t}/out/pareto.json"))  # 17 digits in the file
for r, d in zip(data, full["designs"]):
    assert float(r[i1]) == d["objectives"]["f1"] and float(r[i2]) == d["objectives"]["f2"]
# non-dominated, sorted by f1, on or above f2 = 1 - sqrt(f1)
pts = [(d["objectives"]["f1"], d["objectives"]["f2"]) for d in full["designs"]]
assert pts == sorted(pts)
for i, (x, y) in enumerate(pts):
    assert y >= 1 - x ** 0.5 - 1e-12
    if i: assert y < pts[i - 1][1], (pts[i - 1], (x, y))
k = a["knee"]; assert 0 <= k < n and full["designs"][k]["knee"] is True
assert 0.8 < a["hypervolume_normalised"] <= 1.21
assert a2["front_size"] == n and a2["designs"][5]["x_hex"] == a["designs"][5]["x_hex"]
png = open(f"{t}/out/pareto.png", "rb").read(24)
assert png[:8] == b"\x89PNG\r\n\x1a\n" and int.from_bytes(png[16:20], "big") >= 600
assert a["frames"].startswith("not written")  # the helper's problem has no file
print("export ok:", n, "designs, knee", k, "HV", a["hypervolume_normalised"])
PY

# merge: a into an empty database gives a's front; merging again adds nothing
"$kartopt" pareto --merge "$tmp/a.sqlite" --db "$tmp/m.sqlite" --json > "$tmp/m1.json"
"$kartopt" pareto --merge "$tmp/a.sqlite" "$tmp/b.sqlite" --db "$tmp/m.sqlite" --json > "$tmp/m2.json"
"$kartopt" pareto "$tmp/m.sqlite" --out "$tmp/outm" --json > "$tmp/m.json"
python3 - "$tmp" <<'PY'
import json, sys
t = sys.argv[1]
m1, m2 = json.load(open(f"{t}/m1.json")), json.load(open(f"{t}/m2.json"))
assert m1["runs_added"] > 0 and m2["runs_added"] == 0, (m1, m2)  # b has the same runs
a, m = json.load(open(f"{t}/a.json")), json.load(open(f"{t}/m.json"))
assert a["front_size"] == m["front_size"] and a["evaluations"] == m["evaluations"]
assert [d["x_hex"] for d in a["designs"]] == [d["x_hex"] for d in m["designs"]]
print("merge ok")
PY

# bad input: exit 2 and the file named
set +e
"$kartopt" pareto "$tmp/missing.sqlite" 2> "$tmp/e1"; rc1=$?
echo "not a database" > "$tmp/junk.sqlite"
"$kartopt" pareto "$tmp/junk.sqlite" --out "$tmp/o4" 2> "$tmp/e2"; rc2=$?
"$kartopt" pareto "$tmp/a.sqlite" --objectives f1,corner_time --out "$tmp/o5" 2> "$tmp/e3"; rc3=$?
"$kartopt" pareto --merge --db "$tmp/x.sqlite" 2> "$tmp/e4"; rc4=$?
"$kartopt" pareto "$tmp/a.sqlite" --threads 0 2> "$tmp/e5"; rc5=$?
set -e
[ $rc1 -eq 2 ] && grep -q "missing.sqlite" "$tmp/e1"
[ $rc2 -ne 0 ] && grep -q "junk.sqlite" "$tmp/e2"
[ $rc3 -eq 2 ] && grep -q "corner_time" "$tmp/e3"
[ $rc4 -eq 2 ] && [ $rc5 -eq 2 ]
echo "errors ok"
