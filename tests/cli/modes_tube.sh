# kartopt modes on frames with known answers: a free-free steel tube (six
# rigid-body modes, then bending pairs at the Euler-Bernoulli frequencies
# beta L = 4.7300, 7.8532 within 0.5 %), --max-hz and --count, the VTK files
# (points, lines, one field per mode, legacy and XML), a flat ladder frame
# symmetric about y = 0 (classification: out-of-plane modes exactly symmetric
# or antisymmetric, first twisting below first bending), and usage errors.
set -u
kartopt=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() { # check NAME PYTHON-EXPRESSION-ON-j (the JSON in file $2)
  if python3 - "$2" <<PY
import json, math, sys
j = json.load(open(sys.argv[1]))
ok = $3
if not ok:
    print("values:", json.dumps(j)[:600])
sys.exit(0 if ok else 1)
PY
  then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi
}

cat > "$tmp/tube.yaml" <<'YAML'
name: tube
mesh: {element_length_mm: 125}
groups:
  main: {od_mm: 32, t_mm: 2}
points:
  a: [0, 0, 0]
  b: [5000, 0, 0]
  hub_rl: [0, 0, 0]
  hub_rr: [1000, 0, 0]
  hub_fl: [4000, 0, 0]
  hub_fr: [5000, 0, 0]
tubes:
  - {name: tube, group: main, from: a, to: b}
YAML

# Euler-Bernoulli free-free frequencies of the tube (steel defaults: E 206 GPa, rho 7850)
eb=$(python3 -c "
import math
E, rho, ro, ri, L = 206e9, 7850, 0.016, 0.014, 5.0
I = math.pi*(ro**4-ri**4)/4; A = math.pi*(ro*ro-ri*ri)
c = math.sqrt(E*I/(rho*A*L**4))/(2*math.pi)
print(4.7300407449**2*c, 7.8532046241**2*c)")
f1=${eb% *}; f2=${eb#* }

"$kartopt" modes "$tmp/tube.yaml" --count 4 --json --vtk "$tmp/tube.vtk" >"$tmp/tube.json" \
  || { echo "FAIL modes tube: exit $?"; fail=1; }
check "six rigid-body modes below 1 Hz" "$tmp/tube.json" \
  "len(j['rigid_body_frequencies_Hz']) == 6 and all(abs(f) < 1 for f in j['rigid_body_frequencies_Hz'])"
check "bending pairs at Euler-Bernoulli within 0.5 %" "$tmp/tube.json" \
  "len(j['frequencies_Hz']) == 4 and all(abs(f/$f1-1) < 5e-3 for f in j['frequencies_Hz'][:2]) and all(abs(f/$f2-1) < 5e-3 for f in j['frequencies_Hz'][2:])"
check "mode types named" "$tmp/tube.json" \
  "len(j['mode_types']) == 4 and set(j['mode_types']) <= {'bending', 'twisting', 'in-plane'}"

# VTK (legacy, through ko_io_write_vtk): 41 points, 40 line cells, mode_1..mode_4
# point vectors, each scaled to a largest translation of 1, and the shape of
# mode 1 equal to the one in the .vtu file
"$kartopt" modes "$tmp/tube.yaml" --count 4 --vtk "$tmp/tube.vtu" >/dev/null || { echo "FAIL .vtu"; fail=1; }
if python3 - "$tmp/tube.vtk" "$tmp/tube.vtu" <<'PY'
import re, sys
lines = open(sys.argv[1]).read().split("\n")
assert lines[0].startswith("# vtk DataFile Version")
assert "ASCII" in lines and "DATASET UNSTRUCTURED_GRID" in lines
p = [l for l in lines if l.startswith("POINTS")][0].split()
assert p[1] == "41", p
c = [l for l in lines if l.startswith("CELLS")][0].split()
assert c[1] == "40" and c[2] == "120", c
assert "POINT_DATA 41" in lines
shapes = {}
for k in range(1, 5):
    s = lines.index("mode_%d 3 41 double" % k)
    vec = [list(map(float, x.split())) for x in lines[s + 1:s + 42]]
    assert all(len(v) == 3 for v in vec)
    amax = max((v[0]**2 + v[1]**2 + v[2]**2) ** 0.5 for v in vec)
    assert abs(amax - 1) < 1e-9, amax   # each shape scaled to a largest translation of 1
    shapes[k] = vec
xml = open(sys.argv[2]).read()
m = re.search(r'Name="mode_1"[^>]*>([^<]*)<', xml)
assert m, "no mode_1 in the .vtu"
vals = list(map(float, m.group(1).split()))
assert len(vals) == 123
flat = [x for v in shapes[1] for x in v]
assert max(abs(a - b) for a, b in zip(vals, flat)) < 1e-12
PY
then echo "ok   VTK files (.vtk and .vtu)"; else echo "FAIL VTK files"; fail=1; fi

# --max-hz alone: every elastic mode up to 30 Hz (the two pairs), nothing above
"$kartopt" modes "$tmp/tube.yaml" --max-hz 30 --json >"$tmp/max.json" || { echo "FAIL --max-hz"; fail=1; }
check "--max-hz 30 gives the four modes below 30 Hz" "$tmp/max.json" \
  "len(j['frequencies_Hz']) == 4 and max(j['frequencies_Hz']) <= 30"
"$kartopt" modes "$tmp/tube.yaml" --max-hz 100 --count 2 --json >"$tmp/cap.json" || { echo "FAIL --count --max-hz"; fail=1; }
check "--count caps --max-hz" "$tmp/cap.json" "len(j['frequencies_Hz']) == 2"

# A flat ladder symmetric about y = 0
cat > "$tmp/ladder.yaml" <<'YAML'
name: ladder
mesh: {element_length_mm: 50}
groups:
  main: {od_mm: 32, t_mm: 2}
points:
  fl: [1200, 400, 0]
  fr: [1200, -400, 0]
  ml: [600, 400, 0]
  mr: [600, -400, 0]
  rl: [0, 400, 0]
  rr: [0, -400, 0]
  hub_fl: [1200, 400, 0]
  hub_fr: [1200, -400, 0]
  hub_rl: [0, 400, 0]
  hub_rr: [0, -400, 0]
tubes:
  - {name: left, group: main, from: rl, to: fl}
  - {name: right, group: main, from: rr, to: fr}
  - {name: front, group: main, from: fl, to: fr}
  - {name: middle, group: main, from: ml, to: mr}
  - {name: rear, group: main, from: rl, to: rr}
YAML
"$kartopt" modes "$tmp/ladder.yaml" --count 10 --json >"$tmp/ladder.json" || { echo "FAIL ladder"; fail=1; }
check "ladder: six rigid-body modes" "$tmp/ladder.json" "len(j['rigid_body_frequencies_Hz']) == 6"
check "ladder: out-of-plane modes exactly symmetric or antisymmetric" "$tmp/ladder.json" \
  "all(abs(abs(s) - 1) < 1e-6 for s, t in zip(j['z_symmetry'], j['mode_types']) if t != 'in-plane')"
check "ladder: first twisting below first bending, both found" "$tmp/ladder.json" \
  "j['mode_types'][0] == 'twisting' and 'bending' in j['mode_types'] and j['first_twisting_Hz'] < j['first_bending_Hz']"
check "ladder: planar frame decouples in-plane and out-of-plane" "$tmp/ladder.json" \
  "all(z < 1e-8 or z > 1 - 1e-8 for z in j['z_energy_share'])"

# usage and input errors: exit 2 with one message
"$kartopt" modes --help >/dev/null || { echo "FAIL --help"; fail=1; }
for args in "" "--count 0 $tmp/tube.yaml" "--count x $tmp/tube.yaml" "--max-hz -5 $tmp/tube.yaml" \
            "--bogus $tmp/tube.yaml" "$tmp/tube.yaml $tmp/tube.yaml"; do
  # shellcheck disable=SC2086
  "$kartopt" modes $args >/dev/null 2>"$tmp/err"; rc=$?
  if [ "$rc" -ne 2 ] || [ ! -s "$tmp/err" ]; then echo "FAIL modes $args: rc $rc"; fail=1; else echo "ok   modes $args: rc 2"; fi
done
err=$("$kartopt" modes "$tmp/none.yaml" 2>&1 >/dev/null); rc=$?
if [ "$rc" -ne 2 ] || [[ "$err" != *none.yaml* ]]; then echo "FAIL missing file: $rc $err"; fail=1; else echo "ok   missing file"; fi
err=$("$kartopt" modes "$tmp/tube.yaml" --vtk "$tmp/no/such/dir/x.vtk" 2>&1 >/dev/null); rc=$?
if [ "$rc" -ne 2 ] || [[ "$err" != *x.vtk* ]]; then echo "FAIL unwritable VTK: $rc $err"; fail=1; else echo "ok   unwritable VTK: $err"; fi
exit $fail
