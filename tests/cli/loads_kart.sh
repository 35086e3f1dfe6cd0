# kartopt loads on the test kart (tests/data/vehicle/kart.yaml, Table 1
# geometry): rigid chassis against the closed-form four-spring solution,
# condensed chassis against statics, a lifted inner rear wheel against the
# three-wheel statically determinate solution, rollover (exit 1), bad usage.
set -euo pipefail
kartopt=$1
kart=$KO_SOURCE_DIR/tests/data/vehicle/kart.yaml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$kartopt" loads --help | grep -q "usage: kartopt loads"
"$kartopt" loads "$kart" --ax-g 0 --ay-g 0.5 --steer-deg 0 --rigid --json >"$tmp/rigid.json"
"$kartopt" loads "$kart" --ax-g -0.8 --ay-g 0.6 --steer-deg 10 --json >"$tmp/flex.json"
"$kartopt" loads "$kart" --ax-g 0 --ay-g 1.5 --steer-deg 20 --json >"$tmp/lift.json"
"$kartopt" loads "$kart" --ax-g 0 --ay-g 1.5 --steer-deg 20 | grep -q "lifted"
# the vehicle block from another file: the same result
"$kartopt" loads "$KO_SOURCE_DIR/tests/data/vehicle/kart-frame.yaml" --vehicle "$kart" \
  --ax-g -0.8 --ay-g 0.6 --steer-deg 10 --json >"$tmp/flex2.json"
set +e
"$kartopt" loads "$kart" --ax-g 0 --ay-g 3 --steer-deg 0 --json >"$tmp/roll.json" 2>"$tmp/roll.err"
rc=$?
set -e
[ $rc -eq 1 ] || { echo "rollover exit $rc, expected 1"; exit 1; }
grep -q "rolls over" "$tmp/roll.err"

python3 - "$tmp" <<'PY'
import json, sys
d = sys.argv[1]
m, g, h = 135.0, 9.80665, 0.246
a, b, L, tf, tr = 0.625, 0.47, 1.095, 0.96, 1.16
kf, kr = 64.5e3, 61.3e3
x = [a, a, -b, -b]; y = [0.48, -0.48, 0.58, -0.58]       # hubs about the CG
def close(u, v, rtol, atol=0.0):
    return abs(u - v) <= atol + rtol * max(abs(u), abs(v))

r = json.load(open(d + "/rigid.json"))
assert r["status"] == "ok" and r["in_contact"] == [True] * 4 and r["chassis"] == "rigid"
ay = 0.5 * g
Rf = kf * tf**2 / (kf * tf**2 + kr * tr**2)
want = [m*g*b/L/2 - m*ay*h/tf*Rf, m*g*b/L/2 + m*ay*h/tf*Rf,
        m*g*a/L/2 - m*ay*h/tr*(1-Rf), m*g*a/L/2 + m*ay*h/tr*(1-Rf)]
for got, w in zip(r["loads_N"], want):
    assert close(got, w, 1e-9), (got, w)
assert r["gaps_mm"] == [0.0] * 4

f = json.load(open(d + "/flex.json"))
assert f["status"] == "ok" and f["chassis"] == "condensed"
ax, ay = -0.8 * g, 0.6 * g
F = f["loads_N"]
assert all(v >= 0 for v in F)
assert close(sum(F), m * g, 1e-10)
assert close(sum(yi * Fi for yi, Fi in zip(y, F)), -m * ay * h, 0, 1e-8 * m * g)
assert close(sum(xi * Fi for xi, Fi in zip(x, F)), -m * ax * h, 0, 1e-8 * m * g)
assert f["roll_deg"] > 0           # left turn: the body rolls to the right
f2 = json.load(open(d + "/flex2.json"))
assert f2["loads_N"] == f["loads_N"] and f2["gaps_mm"] == f["gaps_mm"]

l = json.load(open(d + "/lift.json"))
assert l["status"] == "ok"
assert l["in_contact"] == [True, True, False, True], l["in_contact"]
assert l["loads_N"][2] == 0 and l["gaps_mm"][2] > 1.0
ay = 1.5 * g
# three wheels FL FR RR: [1 1 1; y; x] F = (m g, -m ay h, 0), Cramer's rule
S = [0, 1, 3]
M = [[1, 1, 1], [y[i] for i in S], [x[i] for i in S]]
rhs = [m * g, -m * ay * h, 0.0]
def det(A):
    return (A[0][0]*(A[1][1]*A[2][2]-A[1][2]*A[2][1]) - A[0][1]*(A[1][0]*A[2][2]-A[1][2]*A[2][0])
            + A[0][2]*(A[1][0]*A[2][1]-A[1][1]*A[2][0]))
D = det(M)
for c, i in enumerate(S):
    Mc = [row[:] for row in M]
    for rr in range(3): Mc[rr][c] = rhs[rr]
    assert close(l["loads_N"][i], det(Mc) / D, 1e-9), (i, l["loads_N"][i], det(Mc) / D)
assert l["hub_jacking_mm"][0] < 0 < l["hub_jacking_mm"][1]

ro = json.load(open(d + "/roll.json"))
assert ro["status"] == "rollover" and sum(ro["in_contact"]) <= 2
PY

set +e
"$kartopt" loads "$kart" --ax-g 0 --steer-deg 0 2>/dev/null; rc1=$?
"$kartopt" loads "$kart" --ax-g x --ay-g 0 2>/dev/null; rc2=$?
"$kartopt" loads "$KO_SOURCE_DIR/tests/data/vehicle/bad-mass.yaml" --ax-g 0 --ay-g 0 2>"$tmp/err"; rc3=$?
set -e
[ $rc1 -eq 2 ] && [ $rc2 -eq 2 ] && [ $rc3 -eq 2 ]
grep -q "bad-mass.yaml:3:12: key 'vehicle.mass_kg'" "$tmp/err"
echo "loads_kart: ok"
