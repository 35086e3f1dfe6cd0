#!/usr/bin/env bash
# ctest-labels: slow
# The paper's parametric study on coarse settings (2 ms steps): the physics
# that must hold whatever the tuning (removing the stiffening bar, thinning
# the axle or the rails lowers the torsional stiffness), and the table's
# numbers equal those of condense, modes and simulate run one by one.
set -euo pipefail
ko=$1
src=${KO_SOURCE_DIR:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
man=$src/objectives/maneuvers/paper-corner.yaml
frames=()
for i in 1 2 3 4; do frames+=("$src/frames/paper-config$i.yaml"); done

"$ko" compare "${frames[@]}" --maneuver "$man" --dt-ms 2 --out "$tmp/cmp" --json > "$tmp/compare.json"
for f in compare.csv compare.md compare.json lateral_accel.png inner_rear_load.png trajectory.png; do
  [ -s "$tmp/cmp/$f" ] || { echo "missing $f"; exit 1; }
done
for i in 1 2 3 4; do
  f=$src/frames/paper-config$i.yaml
  "$ko" condense "$f" --json > "$tmp/condense$i.json"
  "$ko" static "$f" --case bench-left --json > "$tmp/static$i.json"
  "$ko" modes "$f" --count 12 --json > "$tmp/modes$i.json"
  "$ko" simulate "$f" "$man" --dt-ms 2 --no-plots --out "$tmp/sim$i" --json > "$tmp/sim$i.json" || true
done

python3 - "$tmp" <<'PY'
import json, math, sys
d = sys.argv[1]
rows = json.load(open(f"{d}/compare.json"))["rows"]
assert len(rows) == 4, rows
fail = []
def same(what, a, b, rtol=1e-9):
    if a is None or b is None:
        if a != b: fail.append(f"{what}: {a} vs {b}")
        return
    if not math.isclose(a, b, rel_tol=rtol, abs_tol=1e-12):
        fail.append(f"{what}: compare {a} vs one by one {b}")
for i, r in enumerate(rows, 1):
    c = json.load(open(f"{d}/condense{i}.json"))
    m = json.load(open(f"{d}/modes{i}.json"))
    s = json.load(open(f"{d}/sim{i}.json"))
    st = json.load(open(f"{d}/static{i}.json"))
    same(f"config{i} bench K_T", r["bench_torsional_stiffness_Nmm_per_deg"], st["torsional_stiffness_Nmm_per_deg"])
    same(f"config{i} hub K_T", r["torsional_stiffness_Nmm_per_deg"], c["torsional_stiffness_Nmm_per_deg"])
    same(f"config{i} twist", r["twist_stiffness_N_per_m"], c["twist_stiffness_N_per_m"])
    for w in range(4):
        same(f"config{i} wheel rate {w}", r["wheel_rates_N_per_m"][w], c["wheel_rates_N_per_m"][w])
    bend = next((f for f, t in zip(m["frequencies_Hz"], m["mode_types"]) if t == "bending"), None)
    twist = next((f for f, t in zip(m["frequencies_Hz"], m["mode_types"]) if t == "twisting"), None)
    same(f"config{i} bending", r["first_bending_Hz"], bend, 1e-6)
    same(f"config{i} twisting", r["first_twisting_Hz"], twist, 1e-6)
    for k in ("peak_lateral_accel_g", "inner_rear_lift_time_s", "inner_rear_max_lift_mm",
              "inner_rear_min_load_N"):
        same(f"config{i} {k}", r[k], s[k])
    if r["status"] != s["status"]:
        fail.append(f"config{i} status {r['status']} vs {s['status']}")
kt = [r["bench_torsional_stiffness_Nmm_per_deg"] for r in rows]
tw = [r["twist_stiffness_N_per_m"] for r in rows]
for i, name in ((1, "without the rear bar"), (2, "with the 35x2 axle"), (3, "with 28x2 rails")):
    if not kt[i] < kt[0]:
        fail.append(f"bench K_T {name} ({kt[i]:.0f}) is not below the original ({kt[0]:.0f})")
    if not tw[i] < tw[0]:
        fail.append(f"hub twist stiffness {name} ({tw[i]:.0f}) is not below the original ({tw[0]:.0f})")
if fail:
    print("\n".join(fail)); sys.exit(1)
print("compare: 4 configurations consistent with condense/modes/simulate; K_T", [round(k) for k in kt])
PY
