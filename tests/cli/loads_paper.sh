# kartopt loads on the reference kart (frames/paper-kart.yaml, condensed
# frame): axle loads by statics, equilibrium under combined braking and
# cornering with steer, the same loads through an exported Nastran deck, and
# the paper's finding that the stiffer frames lift the inner rear wheel more
# readily: at 10 deg of steer and 0.9 g the inner rear load of configuration
# 1 is below those of configurations 3 (35x2 axle) and 4 (28x2 main tubes).
set -euo pipefail
kartopt=$1
frames=$KO_SOURCE_DIR/frames
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$kartopt" loads "$frames/paper-kart.yaml" --ax-g 0 --ay-g 0 --json >"$tmp/static.json"
"$kartopt" loads "$frames/paper-kart.yaml" --ax-g -0.5 --ay-g 0.8 --steer-deg 8 --json >"$tmp/comb.json"
# the same kart through a Nastran deck, the vehicle block from the YAML file
"$kartopt" export "$frames/paper-kart.yaml" --bdf "$tmp/kart.bdf" >/dev/null
"$kartopt" loads "$tmp/kart.bdf" --vehicle "$frames/paper-kart.yaml" --ax-g -0.5 --ay-g 0.8 \
  --steer-deg 8 --json >"$tmp/bdf.json"
for c in 1 3 4; do
  "$kartopt" loads "$frames/paper-config$c.yaml" --ax-g 0 --ay-g 0.9 --steer-deg 10 --json >"$tmp/c$c.json"
done
python3 - "$tmp" <<'PY'
import json, sys
d = sys.argv[1]
m, g, h, a, b = 135.0, 9.80665, 0.246, 0.625, 0.47
x = [a, a, -b, -b]; y = [0.48, -0.48, 0.58, -0.58]
def close(u, v, rtol, atol=0.0):
    return abs(u - v) <= atol + rtol * max(abs(u), abs(v))
s = json.load(open(d + "/static.json"))
F = s["loads_N"]
assert s["status"] == "ok" and s["in_contact"] == [True] * 4
assert close(F[0] + F[1], m * g * b / (a + b), 1e-9), F
assert close(F[2] + F[3], m * g * a / (a + b), 1e-9), F
c = json.load(open(d + "/comb.json"))
F = c["loads_N"]; ax, ay = -0.5 * g, 0.8 * g
assert c["status"] == "ok" and all(v >= 0 for v in F) and all(v >= 0 for v in c["gaps_mm"])
assert all(Fi * gi == 0 for Fi, gi in zip(F, c["gaps_mm"]))
assert close(sum(F), m * g, 1e-10)
assert close(sum(yi * Fi for yi, Fi in zip(y, F)), -m * ay * h, 0, 1e-8 * m * g)
assert close(sum(xi * Fi for xi, Fi in zip(x, F)), -m * ax * h, 0, 1e-8 * m * g)
bd = json.load(open(d + "/bdf.json"))
assert all(close(u, v, 1e-6, 1e-6) for u, v in zip(bd["loads_N"], F)), (bd["loads_N"], F)
assert bd["in_contact"] == c["in_contact"]
rl = {k: json.load(open(d + "/c%d.json" % k))["loads_N"][2] for k in (1, 3, 4)}
print("inner rear load at 0.9 g, 10 deg:", rl)
assert rl[1] < rl[3] and rl[1] < rl[4], rl
PY
echo "loads_paper: ok"
