#!/usr/bin/env bash
# Input bytes are checked before libfyaml sees them (src/io/yaml.c): each
# class of hostile file is one error line with exit code 2 that names the
# file (and line and column where a byte is at fault), and none hangs (every
# run under a 20 s timeout): a byte that is not UTF-8 (in a directive, after
# a bare CR, in a scalar, an overlong form, a surrogate), a NUL byte (after a
# tab), a complex key libfyaml crashes on, an alias bomb, a directory, a
# pipe, a device, a file
# above the size limit, an `extend` naming a directory; the frame, maneuver
# and problem readers alike.  UTF-8 text and a small alias still read.
set -u
. "${KO_SOURCE_DIR:?}/tests/cli/lib/expect_run.sh"
expect_setup "$1"
# expect FILE WHERE WORDS: kartopt check FILE, as expect_run.
expect() { expect_run "$2" "$3" "$kartopt" check "$1"; }

# bytes that are not UTF-8: the directive scanner of libfyaml 0.7.12 loops
# forever on the first two (docs/libfyaml.md); the check names the first
# bad byte's line and byte column
printf '%%YAML\xff\n---\nname: x\n' > dir-byte.yaml
expect dir-byte.yaml dir-byte.yaml:1:6: "byte 0xff is not valid UTF-8"
printf '%%FOO \xff\xfe\n---\nname: x\n' > dir-bytes.yaml
expect dir-bytes.yaml dir-bytes.yaml:1:6: "byte 0xff is not valid UTF-8"
printf '%%YAML 1.2 \xff\n---\nname: x\n' > dir-version.yaml
expect dir-version.yaml dir-version.yaml:1:11: "byte 0xff is not valid UTF-8"
printf '%%FOO\r\xfe bar\n---\nname: x\n' > dir-cr.yaml
expect dir-cr.yaml dir-cr.yaml:1:6: "byte 0xfe is not valid UTF-8"
printf 'name: caf\xe9\n' > latin1.yaml
expect latin1.yaml latin1.yaml:1:10: "byte 0xe9 is not valid UTF-8"
printf 'name: x\n# \xc0\xaf overlong slash\n' > overlong.yaml
expect overlong.yaml overlong.yaml:2:3: "byte 0xc0 is not valid UTF-8"
printf 'name: x\nnote: "\xed\xa0\x80"\n' > surrogate.yaml
expect surrogate.yaml surrogate.yaml:2:8: "byte 0xed is not valid UTF-8"
# a NUL after a tab
printf 'name: x\nkey: \t\0v\n' > nul-key.yaml
expect nul-key.yaml nul-key.yaml:2:7: "a NUL byte: not a text file"
# complex keys: libfyaml 0.7.12 writes through NULL cleaning up after the
# parse error of `? a:<TAB>:` (found by fuzz_frame); refused before parsing,
# also in a sequence item
printf 'name: x\n? a:\t:\n' > complex-key.yaml
expect complex-key.yaml complex-key.yaml:2:1: "a complex mapping key"
printf 'tubes:\n  - ? a:\t:\n' > complex-item.yaml
expect complex-item.yaml complex-item.yaml:2:5: "a complex mapping key"
# two escaped quotes in a row in a single-quoted scalar: libfyaml 0.7.12
# reads 'x''''y' as x''' and, past eight chunks, loses 0.5-2 kB (found by
# fuzz_maneuver; the sanitizer builds report the leak if such a scalar
# reaches libfyaml); refused from its bytes as a flow key, a nested block
# key and a value, while one escaped quote still reads
printf "{'''''''''''''''''''''''''''min_speed_m_per_s'''''''''''''''''''''''''''''''}" > quote-key.yaml
expect quote-key.yaml quote-key.yaml:1:2: "key '''''''''''''''''''''''''''min_speed_m_per_s"
printf "name: x\nspeed:\n  'entry''''''''''''''''''''': 18\n" > quote-key-nested.yaml
expect quote-key-nested.yaml quote-key-nested.yaml:3:3: "two escaped quotes in a row ('''') in a single-quoted scalar"
printf "name: 'x''''''''''''''''''''''''y'\n" > quote-value.yaml
expect quote-value.yaml quote-value.yaml:1:7: "key 'name': 'x''''"
printf "name: 'the driver''s kart'\n" > quote-one.yaml
expect quote-one.yaml quote-one.yaml:1:1: "missing hub point 'hub_fl'"

# nine levels of ten aliases each: 1e9 nodes once expanded
python3 - <<'PY'
lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
for i in range(1, 10):
    lines.append("a%d: &a%d [%s]" % (i, i, ", ".join(["*a%d" % (i - 1)] * 10)))
open("bomb.yaml", "w").write("\n".join(lines) + "\n")
PY
expect bomb.yaml bomb.yaml:1:25: "its aliases expand the 121 nodes written to more than 101210"
# five more levels: 1.1e6 nodes, under that limit but 1.5e4 times the 73 written
# (found by fuzz_maneuver: seven levels of nine took 0.77 GB to resolve)
python3 - <<'PY'
lines = ["kind: &a0 [x, x, x, x, x, x, x, x, x, x]"]
for i in range(1, 6):
    lines.append("a%d: &a%d [%s]" % (i, i, ", ".join(["*a%d" % (i - 1)] * 10)))
open("bomb5.yaml", "w").write("\n".join(lines) + "\n")
PY
expect_run bomb5.yaml:1:12: "its aliases expand the 73 nodes written to more than 100730" \
  "$kartopt" simulate "$src/frames/paper-kart.yaml" bomb5.yaml

# not regular files, and one too large (sparse: no disk used)
mkdir dir.yaml
expect dir.yaml dir.yaml: "is a directory, not a file"
mkfifo pipe.yaml
expect pipe.yaml pipe.yaml: "is not a regular file"
expect /dev/zero /dev/zero: "is not a regular file"
truncate -s 17000000 big.yaml
expect big.yaml big.yaml: "holds 17000000 bytes, more than the 16777216"
printf 'extend: dir.yaml\nname: x\n' > extends-dir.yaml
expect extends-dir.yaml extends-dir.yaml:1:9: "key 'extend': extends './dir.yaml', which is a directory"

# the maneuver and problem readers take the same checks
frame=$src/tests/data/frames/small.yaml
printf 'name: m\n\0\n' > nul-maneuver.yaml
expect_run nul-maneuver.yaml:2:1: "a NUL byte" "$kartopt" simulate "$src/frames/paper-kart.yaml" \
  nul-maneuver.yaml --out "$tmp/sim" --no-plots
expect_run pipe.yaml: "is not a regular file" "$kartopt" optimize pipe.yaml --out "$tmp/opt"
printf 'name: p\nframe: caf\xe9.yaml\n' > latin1-problem.yaml
expect_run latin1-problem.yaml:2:11: "byte 0xe9 is not valid UTF-8" "$kartopt" optimize \
  latin1-problem.yaml --out "$tmp/opt"

# UTF-8 text (a comment in French and German) and a small alias read fine
printf 'extend: %s\n# cadre pour l\xc3\xa9preuve, R\xc3\xbcckenlehne\nname: utf8\noverrides:\n  groups:\n    main: &tube {od_mm: 28, t_mm: 2}\n    axle: *tube\n' \
  "$frame" > utf8.yaml
err=$(timeout 20 "$kartopt" check utf8.yaml 2>&1 >/dev/null); rc=$?
case "$rc:$err" in
  0:) echo "ok   utf8.yaml: UTF-8 and an alias read" ;;
  *) echo "FAIL utf8.yaml: exit $rc: $err"; fail=1 ;;
esac
expect_done
