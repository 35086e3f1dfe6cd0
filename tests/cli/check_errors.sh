# kartopt check on bad frame files: each gives exit code 2 and one error line
# naming the file, line and column and the key at fault.
set -u
kartopt=$1
dir=${KO_SOURCE_DIR:?}/tests/data/frames
fail=0
. "${KO_SOURCE_DIR:?}/tests/cli/lib/expect_run.sh"

# expect FILE LINE COL KEY WORDS: exit 2, stderr names FILE:LINE:COL, the key
# and contains WORDS.
# expect_file RUN FILE ...: as expect, running RUN with the error in FILE.
expect() { expect_file "$1" "$@"; }
expect_file() {
  local run=$1 file=$2 line=$3 col=$4 key=$5 words=$6 err rc
  err=$("$kartopt" check "$dir/$run" 2>&1 >/dev/null)
  rc=$?
  if [ "$rc" -ne 2 ]; then
    echo "FAIL $file: exit code $rc, expected 2 ($err)"; fail=1; return
  fi
  if [ "$(printf '%s\n' "$err" | wc -l)" -ne 1 ]; then
    echo "FAIL $file: expected one error line, got: $err"; fail=1; return
  fi
  case "$err" in
    *"$file:$line:$col:"*) ;;
    *) echo "FAIL $file: no '$file:$line:$col:' in: $err"; fail=1; return ;;
  esac
  if [ -n "$key" ]; then
    case "$err" in
      *"key '$key'"*) ;;
      *) echo "FAIL $file: key '$key' not named in: $err"; fail=1; return ;;
    esac
  fi
  case "$err" in
    *"$words"*) expect_case_ok "$file: $err" ;;
    *) echo "FAIL $file: '$words' not in: $err"; fail=1 ;;
  esac
}

expect bad-unknown-key.yaml 11 45 'tubes[1].bend_raduis_mm' "unknown key 'bend_raduis_mm'"
expect bad-missing-hub.yaml 4 1 'points.hub_rr' "missing hub point 'hub_rr'"
# groups with a parent
expect bad-parent-unknown.yaml 4 19 'groups.front.parent' "parent 'mian' is not defined above"
expect bad-parent-section.yaml 4 34 'groups.front.section' "takes the parent's section kind"
expect bad-parent-loop.yaml 5 3 'groups.main' "form a loop"
expect bad-parent-wall.yaml 4 31 'groups.front.t_mm' "the tube would be solid"
expect bad-undefined-point.yaml 11 37 'tubes[1].to' "point 'rear_right' is used but not defined"
expect bad-zero-length.yaml 11 37 'tubes[0].to' "zero length"
expect bad-thick-wall.yaml 4 27 'groups.axle.t_mm' "must be less than od_mm/2"
expect bad-negative.yaml 3 17 'groups.main.od_mm' "must be positive"
expect bad-nan.yaml 9 16 'points.seat[1]' "not a finite number"
expect_file bad-loop-a.yaml bad-loop-b.yaml 2 9 'extend' "extend loop"
expect bad-not-yaml.yaml 3 8 '' "not valid YAML"
expect bad-override-group.yaml 5 5 'overrides.groups.rear_bar2' "unknown group 'rear_bar2'"
expect bad-not-optional.yaml 5 21 'overrides.groups.main.present' "not optional"
expect bad-disconnected.yaml 13 6 'tubes[1]' "not connected"
expect bad-bend-radius.yaml 11 6 'tubes[0]' "bend radius too large"
expect bad-link-dofs.yaml 4 65 'links[0].dofs[1]' "outside 1..6"
expect bad-too-fine.yaml 3 27 'mesh.element_length_mm' "elements of 1e-06 mm on tube 'front', shorter than 0.1 mm"
expect bad-bend-fine.yaml 3 28 'mesh.max_bend_angle_deg' "shorter than 0.1 mm"
expect bad-too-many.yaml 3 27 'mesh.element_length_mm' "more than 200000 elements (at tube 'rail')"
expect bad-unknown-material.yaml 4 40 'groups.main.material' "material 'titanium' is not defined"
expect bad-body-collinear.yaml 4 35 'bodies[0].attach' "lie on one line"
expect bad-body-weights.yaml 4 55 'bodies[0].weights' "expected a list of 3 numbers"

# a file that does not exist: exit 2 naming it
err=$("$kartopt" check "$dir/no-such-frame.yaml" 2>&1 >/dev/null); rc=$?
if [ "$rc" -ne 2 ] || [[ "$err" != *"no-such-frame.yaml"* ]]; then
  echo "FAIL missing file: rc $rc: $err"; fail=1
fi
# usage errors: exit 2
"$kartopt" check >/dev/null 2>&1; rc=$?
[ "$rc" -eq 2 ] || { echo "FAIL no argument: rc $rc"; fail=1; }
"$kartopt" check --bogus "$dir/small.yaml" >/dev/null 2>&1; rc=$?
[ "$rc" -eq 2 ] || { echo "FAIL unknown option: rc $rc"; fail=1; }
expect_done
