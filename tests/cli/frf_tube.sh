# kartopt frf on a free-free steel tube (L = 5 m, 32x2), where the answers
# are known: the tip driving-point accelerance at low frequency is the
# rigid-body mass line 1/m + (L/2)^2/(m L^2/12) = 4/m (translation plus
# pitch); at the first bending resonance the mass-normalised free-free shape
# has phi(L)^2 = 4/m, so |A| = 4/(2 zeta m) at the frequency kartopt modes
# reports; reciprocity H_ab = H_ba; the CSV and PNG outputs; bad input.
set -u
kartopt=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
ok() { echo "ok   $1"; }
bad() { echo "FAIL $1"; fail=1; }

cat > "$tmp/tube.yaml" <<'YAML'
name: tube
mesh: {element_length_mm: 125}
groups:
  main: {od_mm: 32, t_mm: 2}
points:
  a: [0, 0, 0]
  b: [5000, 0, 0]
  m: [1500, 0, 0]
  hub_rl: [0, 0, 0]
  hub_rr: [1000, 0, 0]
  hub_fl: [4000, 0, 0]
  hub_fr: [5000, 0, 0]
tubes:
  - {name: tube, group: main, from: a, to: b}
YAML
mass=$(python3 -c "import math; print(7850*math.pi*(0.016**2-0.014**2)*5.0)")

# low frequency: the mass line 4/m, in phase with the force
"$kartopt" frf "$tmp/tube.yaml" --excite b:z --response b --from 0.25 --to 1 --step 0.25 \
  --damping 0.01 --json >"$tmp/low.json" || bad "frf low: exit $?"
python3 - "$tmp/low.json" "$mass" <<'PY' && ok "mass line 4/m at 0.25 Hz within 0.5 %" || bad "mass line"
import json, sys
j = json.load(open(sys.argv[1])); m = float(sys.argv[2])
a, p = j["magnitude_m_per_s2_per_N"][0], j["phase_deg"][0]
print("  |A(0.25 Hz)| =", a, "4/m =", 4 / m, "phase", p)
assert j["rigid_body_modes"] == 6
assert abs(a / (4 / m) - 1) < 5e-3 and abs(p) < 1
PY

# resonance: peak at the first bending frequency, |A| = 4 / (2 zeta m)
"$kartopt" modes "$tmp/tube.yaml" --count 2 --json >"$tmp/modes.json" || bad "modes"
"$kartopt" frf "$tmp/tube.yaml" --excite b:z --response b:z --from 6 --to 10 --step 0.01 \
  --damping 0.01 --json --csv "$tmp/res.csv" --plot "$tmp/res.png" >"$tmp/res.json" || bad "frf resonance"
python3 - "$tmp/res.json" "$tmp/modes.json" "$mass" <<'PY' && ok "resonance peak at f1, 4/(2 zeta m) within 3 %" || bad "resonance"
import json, sys
j = json.load(open(sys.argv[1])); md = json.load(open(sys.argv[2])); m = float(sys.argv[3])
f1 = md["frequencies_Hz"][0]
pk = j["peaks"][0]
print("  peak", pk, "f1", f1, "4/(2 zeta m)", 4 / (0.02 * m))
assert abs(pk["frequency_Hz"] - f1) <= 0.01
assert abs(pk["magnitude"] / (4 / (0.02 * m)) - 1) < 0.03
i = j["frequency_Hz"].index(pk["frequency_Hz"])
assert abs(abs(j["phase_deg"][i]) - 90) < 10   # quadrature at resonance
PY
python3 - "$tmp/res.csv" "$tmp/res.json" <<'PY' && ok "CSV columns and values" || bad "CSV"
import csv, json, sys
rows = list(csv.reader(open(sys.argv[1])))
j = json.load(open(sys.argv[2]))
assert rows[0] == ["frequency_Hz", "magnitude", "phase_deg"], rows[0]
assert rows[1] == ["Hz", "m/s^2/N", "deg"], rows[1]
data = [[float(x) for x in r] for r in rows[2:]]
assert len(data) == 401 == len(j["frequency_Hz"])
assert abs(data[0][0] - 6) < 1e-12 and abs(data[-1][0] - 10) < 1e-9
assert all(abs(d[1] - a) <= 1e-9 * a for d, a in zip(data, j["magnitude_m_per_s2_per_N"]))
PY
if [ "$(head -c 8 "$tmp/res.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ]; then ok "PNG written"; else bad "PNG"; fi

# reciprocity between two points and directions
"$kartopt" frf "$tmp/tube.yaml" --excite m:z --response b:z --json >"$tmp/ab.json" || bad "frf ab"
"$kartopt" frf "$tmp/tube.yaml" --excite b:z --response m:z --json >"$tmp/ba.json" || bad "frf ba"
python3 - "$tmp/ab.json" "$tmp/ba.json" <<'PY' && ok "reciprocity H_mb = H_bm" || bad "reciprocity"
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
assert len(a["frequency_Hz"]) == 129   # 30..350 Hz in 2.5 Hz steps, the defaults
assert all(abs(x - y) <= 1e-10 * x for x, y in zip(a["magnitude_m_per_s2_per_N"], b["magnitude_m_per_s2_per_N"]))
assert all(abs(x - y) <= 1e-6 for x, y in zip(a["phase_deg"], b["phase_deg"]))
PY

# bad input: exit 2, one message naming what is wrong
expect2() { # WORDS ARGS...
  local words=$1; shift
  err=$("$kartopt" frf "$@" 2>&1 >/dev/null); rc=$?
  if [ "$rc" -ne 2 ] || [[ "$err" != *"$words"* ]]; then bad "frf $*: rc $rc: $err"; else ok "frf $*: $err"; fi
}
expect2 "no point named 'nowhere'" "$tmp/tube.yaml" --excite nowhere:z --response b
expect2 "direction 'w'" "$tmp/tube.yaml" --excite a:w --response b
expect2 "--step" "$tmp/tube.yaml" --excite a --response b --step 0
expect2 "--damping" "$tmp/tube.yaml" --excite a --response b --damping -0.1
expect2 "--excite and --response" "$tmp/tube.yaml" --excite a
expect2 "needs a number" "$tmp/tube.yaml" --excite a --response b --from abc
expect2 "none.yaml" "$tmp/none.yaml" --excite a --response b
"$kartopt" frf --help >/dev/null || bad "--help"
exit $fail
