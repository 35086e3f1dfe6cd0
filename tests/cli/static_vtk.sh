#!/usr/bin/env bash
# kartopt static --vtk on the reference kart's bench test, read back with
# VTK's own reader (python3-vtk9): one point per node, the loaded point's
# vertical displacement and the peak von Mises stress equal the ones the
# command reports in JSON.  Skips (exit 0, with a note) without VTK.
set -euo pipefail
exe=$1
src=${KO_SOURCE_DIR:?KO_SOURCE_DIR must name the source tree}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
frame=$src/frames/paper-kart.yaml
"$exe" static "$frame" --case bench-left --vtk "$tmp/bench.vtu" --json > "$tmp/bench.json"
"$exe" check "$frame" --json > "$tmp/check.json"
py=""
for p in python3 /usr/bin/python3; do
  if command -v "$p" >/dev/null && "$p" -c "import vtkmodules.vtkIOXML" 2>/dev/null; then py=$p; break; fi
done
if [ -z "$py" ]; then echo "SKIP: no python3 with VTK (python3-vtk9)"; exit 0; fi
"$py" - "$tmp/bench.vtu" "$tmp/bench.json" "$tmp/check.json" <<'PY'
import json, sys, math
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
r = vtkXMLUnstructuredGridReader(); r.SetFileName(sys.argv[1]); r.Update()
g = r.GetOutput()
s = json.load(open(sys.argv[2])); c = json.load(open(sys.argv[3]))
assert g.GetNumberOfPoints() == c["nodes"], (g.GetNumberOfPoints(), c["nodes"])
u = g.GetPointData().GetArray("displacement_m")
vm = g.GetCellData().GetArray("von_mises_Pa")
node = s["points"]["sx"]["node"]
dz = u.GetTuple3(node)[2] * 1e3
assert math.isclose(dz, s["points"]["sx"]["dz_mm"], rel_tol=1e-9), (dz, s["points"]["sx"])
peak = vm.GetRange()[1] / 1e6
assert math.isclose(peak, s["max_von_mises_MPa"], rel_tol=1e-9), (peak, s["max_von_mises_MPa"])
print(f"static --vtk: {g.GetNumberOfPoints()} points, dz(sx) {dz:.4f} mm, peak von Mises {peak:.2f} MPa")
PY
