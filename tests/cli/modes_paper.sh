# The paper's dynamic targets on the reference kart (bare frame, free-free;
# paper p. 7, DESIGN.md 3.4): six rigid-body modes below 1 Hz, the first
# out-of-plane bending mode at 41.8 Hz and the first twisting mode at 46.5 Hz,
# each within 10 %; the driving-point accelerance at the left stub axle peaks
# at the grid frequency nearest a low out-of-plane mode.  The second twisting
# mode (paper 102.2 Hz) is printed, not asserted: see docs/modes.md.
set -u
kartopt=$1
frame=${KO_SOURCE_DIR:?}/frames/paper-kart.yaml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
"$kartopt" modes "$frame" --max-hz 350 --json >"$tmp/m.json" || { echo "FAIL modes: exit $?"; exit 1; }
python3 - "$tmp/m.json" <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
rb, f, t = j["rigid_body_frequencies_Hz"], j["frequencies_Hz"], j["mode_types"]
print("rigid-body modes:", len(rb), "max |f| = %.2g Hz" % max(abs(x) for x in rb))
print("elastic modes up to 350 Hz: %d (paper: 37)" % len(f))
b, t1, t2 = j["first_bending_Hz"], j["first_twisting_Hz"], j["second_twisting_Hz"]
print("first bending %.2f Hz (paper 41.8, %+.1f %%)" % (b, 100 * (b / 41.8 - 1)))
print("first twisting %.2f Hz (paper 46.5, %+.1f %%)" % (t1, 100 * (t1 / 46.5 - 1)))
if t2 is not None:
    print("second twisting %.2f Hz (paper 102.2, %+.1f %%) - not asserted" % (t2, 100 * (t2 / 102.2 - 1)))
ok = True
def need(cond, what):
    global ok
    print(("ok   " if cond else "FAIL ") + what)
    ok = ok and cond
need(len(rb) == 6 and all(abs(x) < 1 for x in rb), "six rigid-body modes below 1 Hz")
need(all(x <= 350 for x in f) and len(f) == len(t), "elastic modes up to 350 Hz, each typed")
need(abs(b / 41.8 - 1) < 0.10, "first bending within 10 % of 41.8 Hz")
need(abs(t1 / 46.5 - 1) < 0.10, "first twisting within 10 % of 46.5 Hz")
need(t[0] in ("bending", "twisting") and t[1] in ("bending", "twisting"),
     "the two lowest elastic modes are out of plane")
sys.exit(0 if ok else 1)
PY
"$kartopt" frf "$frame" --excite stub_l:z --response stub_l:z --json >"$tmp/f.json" \
  || { echo "FAIL frf: exit $?"; exit 1; }
python3 - "$tmp/f.json" "$tmp/m.json" <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1])); m = json.load(open(sys.argv[2]))
low = [x for x, t in zip(m["frequencies_Hz"], m["mode_types"]) if t != "in-plane"][:2]
pk = sorted(p["frequency_Hz"] for p in j["peaks"])
print("driving-point peaks:", pk, "low out-of-plane modes:", low)
assert len(j["frequency_Hz"]) == 129 and j["damping_ratio"] == 0.01
# the 2.5 Hz grid point nearest one of the two low out-of-plane modes is a peak
assert any(abs(p - f) <= 1.25 for p in pk for f in low)
assert all(x > 0 for x in j["magnitude_m_per_s2_per_N"])
print("ok   FRF peak at a low out-of-plane mode")
PY
exit $fail
