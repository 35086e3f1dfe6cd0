#!/usr/bin/env bash
# kartopt export --bdf, then every command reads the deck as a frame: the
# bench test (K_T, loaded-point deflection, peak stress) and the hub
# compliance of the exported BDF match the YAML original to 1e-9 in each
# field format (small field: 1e-4); the deck is a SOL 101 input; bad BDF
# input through the CLI names the file and line, exit 2.
set -euo pipefail
exe=$1
src=${KO_SOURCE_DIR:?KO_SOURCE_DIR must name the source tree}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

small=$src/tests/data/frames/small.yaml
kart=$src/tests/data/vehicle/kart-frame.yaml
"$exe" static "$small" --case twist --json > "$tmp/static.yaml.json"
"$exe" condense "$kart" --json > "$tmp/condense.yaml.json"
for fmt in large free small; do
  "$exe" export "$small" --bdf "$tmp/small.$fmt.bdf" --format "$fmt" --case twist --json \
    > "$tmp/export.$fmt.json"
  "$exe" export "$kart" --bdf "$tmp/kart.$fmt.bdf" --format "$fmt" > /dev/null
  "$exe" static "$tmp/small.$fmt.bdf" --case twist --json > "$tmp/static.$fmt.json"
  "$exe" condense "$tmp/kart.$fmt.bdf" --json > "$tmp/condense.$fmt.json"
done

python3 - "$tmp" <<'PY'
import json, sys, os
t = sys.argv[1]
def load(n): return json.load(open(os.path.join(t, n)))
def close(a, b, rtol, what):
    assert abs(a - b) <= rtol * max(abs(a), abs(b)), (what, a, b)
sy, cy = load("static.yaml.json"), load("condense.yaml.json")
for fmt, rtol in (("large", 1e-9), ("free", 1e-9), ("small", 1e-4)):
    s, c, e = load("static.%s.json" % fmt), load("condense.%s.json" % fmt), load("export.%s.json" % fmt)
    assert e["cases"] == ["twist"] and e["bdf_format"] == fmt, e
    for k in ("torsional_stiffness_Nmm_per_deg", "loaded_point_dz_mm", "max_von_mises_MPa"):
        close(s[k], sy[k], rtol, fmt + " " + k)
    assert s["max_von_mises_member"] == sy["max_von_mises_member"], (s, sy)
    for i in range(4):
        for j in range(4):
            a, b = c["hub_compliance_m_per_N"][i][j], cy["hub_compliance_m_per_N"][i][j]
            assert abs(a - b) <= rtol * abs(cy["hub_compliance_m_per_N"][i][i]), (fmt, i, j, a, b)
    close(c["torsional_stiffness_Nmm_per_deg"], cy["torsional_stiffness_Nmm_per_deg"], rtol, fmt)
print("BDF round trip through the CLI: K_T %.6g N mm/deg, C_11 %.6g m/N"
      % (sy["torsional_stiffness_Nmm_per_deg"], cy["hub_compliance_m_per_N"][0][0]))
PY

# a SOL 101 deck: executive control, one SUBCASE with SPC and LOAD, bulk data
deck=$tmp/small.large.bdf
grep -q "^SOL 101$" "$deck"
grep -q "^CEND$" "$deck"
[ "$(grep -c '^SUBCASE' "$deck")" -eq 1 ]
grep -q "^  SPC = 1$" "$deck"
grep -q "^  LOAD = 1$" "$deck"
grep -q "^BEGIN BULK$" "$deck"
grep -q "^ENDDATA$" "$deck"
grep -q "^GRID\*" "$deck"
grep -q "^CBEAM\*" "$deck"
grep -q "^PBEAML\*" "$deck"
# no line of a fixed-field deck is wider than 80 columns
for f in "$tmp"/*.large.bdf "$tmp"/*.small.bdf; do
  awk -v f="$f" 'length($0) > 80 && !/^\$/ { print f ": line " NR " is " length($0) " wide"; bad = 1 } END { exit bad }' "$f"
done

# bad BDF input through a command: file and line named, exit 2
printf 'GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nCBEAM,1,5,1,2,0.,0.,1.\n' > "$tmp/bad.bdf"
set +e
"$exe" check "$tmp/bad.bdf" 2> "$tmp/err"
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "bad BDF: exit $rc, want 2"; cat "$tmp/err"; exit 1; }
grep -q "bad.bdf:3:" "$tmp/err" || { cat "$tmp/err"; exit 1; }
grep -q "property 5 is not defined" "$tmp/err" || { cat "$tmp/err"; exit 1; }
