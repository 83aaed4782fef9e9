#!/bin/sh
# The user-facing scripts and tools, headless: pipelines/2dof-passive.sh to a
# CSV, hapticplay to a CSV, and the clear errors of both on bad input.
# usage: scripts_test.sh SOURCE_ROOT BUILD_ROOT
set -eu
src=$1 build=$2
export PATH="$build/gst/tools:$PATH"
unset DISPLAY WAYLAND_DISPLAY
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

hapticgen -q --scene pan --frames 20 --velocity 100,0 -o "$dir/pan.webm"

bash "$src/pipelines/2dof-passive.sh" "$dir/pan.webm" --fast --device "record:$dir/a.csv" \
  >"$dir/a.log" 2>&1 || { cat "$dir/a.log"; fail "2dof-passive.sh failed"; }
[ "$(wc -l <"$dir/a.csv")" -eq 21 ] || fail "2dof-passive.sh: expected 20 rows"
tail -n 1 "$dir/a.csv" | awk -F, '{ exit !($2 > 0.5 && $2 < 2.0) }' || fail "2dof-passive.sh: fx not rightwards"

hapticplay "$dir/pan.webm" --fast --law linear --device "record:$dir/b.csv" >"$dir/b.log" 2>&1 ||
  { cat "$dir/b.log"; fail "hapticplay failed"; }
grep -q "20 frames rendered" "$dir/b.log" || { cat "$dir/b.log"; fail "hapticplay: no summary"; }
tail -n 1 "$dir/b.csv" | awk -F, '{ exit !($2 > 1.9 && $2 <= 2.0) }' || fail "hapticplay linear: fx should be near fmax"

hapticgen -q --scene cube --frames 15 -o "$dir/cube.webm" --model "$dir/cube.yml"
bash "$src/pipelines/6dof-cube.sh" "$dir/cube.webm" "$dir/cube.yml" --fast --device "record:$dir/g.csv" \
  >"$dir/g.log" 2>&1 || { cat "$dir/g.log"; fail "6dof-cube.sh failed"; }
[ "$(wc -l <"$dir/g.csv")" -eq 16 ] || fail "6dof-cube.sh: expected 15 rows"
tail -n 1 "$dir/g.csv" | awk -F, '{ exit !($5 != 0 && $2 > 0) }' || fail "6dof-cube.sh: no torque or wrong force"

set +e
hapticplay "$dir/missing.webm" >"$dir/c.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "cannot read" "$dir/c.log" || fail "hapticplay missing file: rc $rc"
hapticplay "$dir/pan.webm" --law cubic >"$dir/d.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "arctan or linear" "$dir/d.log" || fail "hapticplay bad law: rc $rc"
printf 'not a video' >"$dir/bad.webm"
hapticplay "$dir/bad.webm" --fast --no-video >"$dir/e.log" 2>&1; rc=$?
[ $rc -eq 1 ] && grep -q "error" "$dir/e.log" || { cat "$dir/e.log"; fail "hapticplay corrupt file: rc $rc"; }
bash "$src/pipelines/2dof-passive.sh" --law cubic >"$dir/f.log" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "2dof-passive.sh bad law: rc $rc"
echo "scripts: ok"
