#!/bin/sh
# The user-facing scripts and tools, headless: pipelines/*.sh and hapticplay
# (each scene) to CSVs, the chain dropped into playbin's video-filter, and the
# clear errors of both on bad input.
# usage: scripts_test.sh SOURCE_ROOT BUILD_ROOT
set -eu
src=$1 build=$2
export PATH="$build/gst/tools:$PATH"
unset DISPLAY WAYLAND_DISPLAY
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

hapticgen -q --scene pan --size 320x240 --frames 20 --velocity 100,0 -o "$dir/pan.webm"

bash "$src/pipelines/2dof-passive.sh" "$dir/pan.webm" --fast --device "record:$dir/a.csv" \
  >"$dir/a.log" 2>&1 || { cat "$dir/a.log"; fail "2dof-passive.sh failed"; }
[ "$(wc -l <"$dir/a.csv")" -eq 21 ] || fail "2dof-passive.sh: expected 20 rows"
tail -n 1 "$dir/a.csv" | awk -F, '{ exit !($2 > 0.5 && $2 < 2.0) }' || fail "2dof-passive.sh: fx not rightwards"

hapticplay "$dir/pan.webm" --fast --law linear --device "record:$dir/b.csv" >"$dir/b.log" 2>&1 ||
  { cat "$dir/b.log"; fail "hapticplay failed"; }
grep -q "20 frames rendered" "$dir/b.log" || { cat "$dir/b.log"; fail "hapticplay: no summary"; }
tail -n 1 "$dir/b.csv" | awk -F, '{ exit !($2 > 1.9 && $2 <= 2.0) }' || fail "hapticplay linear: fx should be near fmax"

hapticgen -q --scene cube --size 320x240 --frames 15 -o "$dir/cube.webm" --model "$dir/cube.yml"
bash "$src/pipelines/6dof-cube.sh" "$dir/cube.webm" "$dir/cube.yml" --fast --device "record:$dir/g.csv" \
  >"$dir/g.log" 2>&1 || { cat "$dir/g.log"; fail "6dof-cube.sh failed"; }
[ "$(wc -l <"$dir/g.csv")" -eq 16 ] || fail "6dof-cube.sh: expected 15 rows"
tail -n 1 "$dir/g.csv" | awk -F, '{ exit !($5 != 0 && $2 > 0) }' || fail "6dof-cube.sh: no torque or wrong force"

# rows CSV: header plus one row per frame.
rows() { [ "$(wc -l <"$1")" -eq $(($2 + 1)) ] || fail "$1: expected $2 rows, got $(($(wc -l <"$1") - 1))"; }
# mean_fx CSV: mean fx over the frames after the first two (no motion yet).
mean_fx() { awk -F, 'NR > 3 { s += $2; n++ } END { printf "%.3f", n ? s / n : 0 }' "$1"; }

# hapticplay builds only what each scene needs.
hapticplay "$dir/pan.webm" --print-pipeline >"$dir/p2.txt"
grep -q "flowvelocity" "$dir/p2.txt" && ! grep -q "posit-pose\|roi-mode" "$dir/p2.txt" ||
  fail "2dof pipeline: $(cat "$dir/p2.txt")"
hapticplay "$dir/pan.webm" --scene 3dof --print-pipeline 2>/dev/null >"$dir/p3.txt"
grep -q "featuretrack roi-mode=" "$dir/p3.txt" && ! grep -q "posit-pose" "$dir/p3.txt" ||
  fail "3dof pipeline: $(cat "$dir/p3.txt")"
hapticplay "$dir/cube.webm" --scene 6dof --model "$dir/cube.yml" --print-pipeline >"$dir/p6.txt"
grep -q "posit-pose" "$dir/p6.txt" && ! grep -q "flowvelocity\|roi-mode" "$dir/p6.txt" ||
  fail "6dof pipeline: $(cat "$dir/p6.txt")"

# 3DOF: two objects moving opposite ways over a static background; a fixed
# region on each feels that one (object 1 rightwards, object 2 leftwards).
hapticgen -q --scene objects --size 320x240 --frames 20 --velocity 100,0 -o "$dir/obj.webm"
hapticplay "$dir/obj.webm" --scene 3dof --fast --device "record:$dir/h1.csv" --roi 0.32,0.27,0.25 \
  >"$dir/h1.log" 2>&1 || { cat "$dir/h1.log"; fail "hapticplay 3dof failed"; }
rows "$dir/h1.csv" 20
fx=$(mean_fx "$dir/h1.csv")
awk -v f="$fx" 'BEGIN { exit !(f > 0.5 && f < 2.0) }' || fail "hapticplay 3dof object 1: fx $fx, want rightwards"
hapticplay "$dir/obj.webm" --scene 3dof --fast --device "record:$dir/h2.csv" --roi 0.62,0.7,0.25 \
  >"$dir/h2.log" 2>&1 || { cat "$dir/h2.log"; fail "hapticplay 3dof failed"; }
fx=$(mean_fx "$dir/h2.csv")
awk -v f="$fx" 'BEGIN { exit !(f < -0.5 && f > -2.0) }' || fail "hapticplay 3dof object 2: fx $fx, want leftwards"
# With the simulated device the region comes from its grip (roi-mode=pointer),
# with record: from --roi.
hapticplay "$dir/obj.webm" --scene 3dof --print-pipeline | grep -q "roi-mode=pointer" ||
  fail "3dof with sim: not roi-mode=pointer"
hapticplay "$dir/obj.webm" --scene 3dof --device "record:$dir/x.csv" --print-pipeline |
  grep -q "roi-mode=fixed" || fail "3dof with record: not roi-mode=fixed"
# The simulated hand takes the grip from the centre onto object 1, then onto
# object 2 (eq. (8a)/(8b), G6X3 workspace 120 x 152 mm): each is felt in turn.
# Real time (the hand moves in device time), 0.7 s each.
printf '0,0,0,0\n0.05,-0.021,0.0348,0\n100,-0.021,0.0348,0\n' >"$dir/hand1.csv"
printf '0,0,0,0\n0.05,0.015,-0.0304,0\n100,0.015,-0.0304,0\n' >"$dir/hand2.csv"
for n in 1 2; do
  hapticplay "$dir/obj.webm" --scene 3dof --device sim --sim-hand "$dir/hand$n.csv" --roi 0.5,0.5,0.25 \
    --record "$dir/h3$n.csv" >"$dir/h3$n.log" 2>&1 || { cat "$dir/h3$n.log"; fail "hapticplay 3dof pointer failed"; }
  rows "$dir/h3$n.csv" 20
done
fx=$(mean_fx "$dir/h31.csv")
awk -v f="$fx" 'BEGIN { exit !(f > 0.5) }' || fail "hapticplay 3dof pointer on object 1: fx $fx, want rightwards"
fx=$(mean_fx "$dir/h32.csv")
awk -v f="$fx" 'BEGIN { exit !(f < -0.5) }' || fail "hapticplay 3dof pointer on object 2: fx $fx, want leftwards"
bash "$src/pipelines/3dof-active.sh" "$dir/obj.webm" --fast --device "record:$dir/h4.csv" --roi 0.32,0.27,0.25 \
  >"$dir/h4.log" 2>&1 || { cat "$dir/h4.log"; fail "3dof-active.sh failed"; }
rows "$dir/h4.csv" 20
fx=$(mean_fx "$dir/h4.csv")
awk -v f="$fx" 'BEGIN { exit !(f > 0.5) }' || fail "3dof-active.sh object 1: fx $fx, want rightwards"

# 6DOF: force and torque.
hapticplay "$dir/cube.webm" --scene 6dof --model "$dir/cube.yml" --fast --device "record:$dir/k.csv" \
  >"$dir/k.log" 2>&1 || { cat "$dir/k.log"; fail "hapticplay 6dof failed"; }
rows "$dir/k.csv" 15
grep -q "|T| max" "$dir/k.log" || { cat "$dir/k.log"; fail "hapticplay 6dof: no torque in the summary"; }
tail -n 1 "$dir/k.csv" | awk -F, '{ exit !(($5 != 0 || $6 != 0 || $7 != 0) && $2 > 0) }' ||
  fail "hapticplay 6dof: no torque or wrong force"

# --overlay: drawn when the element is there, a clear refusal when not.
if gst-inspect-1.0 hapticoverlay >/dev/null 2>&1; then
  hapticplay "$dir/obj.webm" --scene 3dof --overlay --no-video --fast --device "record:$dir/o.csv" \
    >"$dir/o.log" 2>&1 || { cat "$dir/o.log"; fail "hapticplay --overlay failed"; }
  rows "$dir/o.csv" 20
else
  set +e
  hapticplay "$dir/pan.webm" --overlay --fast >"$dir/o.log" 2>&1; rc=$?
  set -e
  [ $rc -eq 2 ] && grep -q "hapticoverlay" "$dir/o.log" || { cat "$dir/o.log"; fail "hapticplay --overlay without the element: rc $rc"; }
fi

# The drop-in: the chain as playbin's video-filter, played to EOS; the
# description ends with the tee's video branch, the only unlinked src pad.
timeout 60 gst-launch-1.0 playbin uri="file://$dir/pan.webm" video-sink=fakesink audio-sink=fakesink flags=video \
  video-filter="featuretrack ! flowvelocity ! gaincontrol ! tee name=ht ht. ! queue ! spidarsink device=record location=$dir/pb.csv sync=false ht. ! queue" \
  >"$dir/pb.log" 2>&1 || { cat "$dir/pb.log"; fail "playbin video-filter did not play to EOS"; }
grep -q "Got EOS" "$dir/pb.log" || { cat "$dir/pb.log"; fail "playbin: no EOS"; }
rows "$dir/pb.csv" 20
fx=$(mean_fx "$dir/pb.csv")
awk -v f="$fx" 'BEGIN { exit !(f > 0.5 && f < 2.0) }' || fail "playbin: fx $fx, want rightwards"
# The same with spidarsink keeping time (sync=true, async=true): preroll must not stall.
timeout 60 gst-launch-1.0 playbin uri="file://$dir/pan.webm" video-sink=fakesink audio-sink=fakesink flags=video \
  video-filter="featuretrack ! flowvelocity ! gaincontrol ! tee name=ht ht. ! queue ! spidarsink device=sim ht. ! queue" \
  >"$dir/pc.log" 2>&1 || { cat "$dir/pc.log"; fail "playbin with spidarsink device=sim sync=true stalled or failed"; }
bash "$src/pipelines/playbin.sh" "$dir/pan.webm" --fast --device "record:$dir/pd.csv" >"$dir/pd.log" 2>&1 ||
  { cat "$dir/pd.log"; fail "playbin.sh failed"; }
rows "$dir/pd.csv" 20

set +e
hapticplay "$dir/missing.webm" >"$dir/c.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "cannot read" "$dir/c.log" || fail "hapticplay missing file: rc $rc"
hapticplay "$dir/pan.webm" --law cubic >"$dir/d.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "arctan or linear" "$dir/d.log" || fail "hapticplay bad law: rc $rc"
printf 'not a video' >"$dir/bad.webm"
hapticplay "$dir/bad.webm" --fast --no-video >"$dir/e.log" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "is not a video file" "$dir/e.log" || { cat "$dir/e.log"; fail "hapticplay corrupt file: rc $rc"; }
bash "$src/pipelines/2dof-passive.sh" --law cubic >"$dir/f.log" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "2dof-passive.sh bad law: rc $rc"
# expect_usage NAME MESSAGE COMMAND...: exit code 2 and MESSAGE on the output.
expect_usage() {
  name=$1 msg=$2
  shift 2
  "$@" >"$dir/u.log" 2>&1
  rc=$?
  [ $rc -eq 2 ] && grep -q -- "$msg" "$dir/u.log" || { cat "$dir/u.log"; fail "$name: rc $rc"; }
}
expect_usage "hapticplay unknown scene" "2dof, 3dof or 6dof" hapticplay "$dir/pan.webm" --scene 4dof
expect_usage "hapticplay 6dof without model" "needs --model" hapticplay "$dir/cube.webm" --scene 6dof
expect_usage "hapticplay missing model" "cannot read the model" \
  hapticplay "$dir/cube.webm" --scene 6dof --model "$dir/missing.yml"
expect_usage "hapticplay model for 2dof" "for --scene 6dof" hapticplay "$dir/pan.webm" --model "$dir/cube.yml"
expect_usage "hapticplay roi for 2dof" "for --scene 3dof" hapticplay "$dir/pan.webm" --roi-mode fixed
expect_usage "hapticplay bad roi-mode" "pointer, navigation, fixed or lock" \
  hapticplay "$dir/obj.webm" --scene 3dof --roi-mode mouse
expect_usage "hapticplay pointer without device" "no device" \
  hapticplay "$dir/obj.webm" --scene 3dof --roi-mode pointer --device "record:$dir/x.csv"
expect_usage "hapticplay navigation headless" "video window" \
  hapticplay "$dir/obj.webm" --scene 3dof --roi-mode navigation
expect_usage "hapticplay bad device" "sim, usb or record" hapticplay "$dir/pan.webm" --device falcon
expect_usage "hapticplay bad roi" "X,Y" hapticplay "$dir/obj.webm" --scene 3dof --roi 0.5
expect_usage "hapticplay sim-hand without sim" "wants --device sim" \
  hapticplay "$dir/obj.webm" --scene 3dof --device "record:$dir/x.csv" --sim-hand "$dir/hand1.csv"
expect_usage "3dof-active.sh bad roi-mode" "pointer, navigation, fixed or lock" \
  bash "$src/pipelines/3dof-active.sh" "$dir/obj.webm" --roi-mode mouse
expect_usage "playbin.sh missing file" "cannot read" bash "$src/pipelines/playbin.sh" "$dir/missing.webm"
expect_usage "playbin.sh 6dof without model" "needs --model" \
  bash "$src/pipelines/playbin.sh" "$dir/cube.webm" --scene 6dof
expect_usage "hapticplay record: and --record" "both name the one file" \
  hapticplay "$dir/pan.webm" --device "record:$dir/x1.csv" --record "$dir/x2.csv"
[ ! -e "$dir/x1.csv" ] && [ ! -e "$dir/x2.csv" ] || fail "hapticplay record: and --record wrote a file"
expect_usage "6dof-cube.sh bad method" "iterative, posit, epnp, sqpnp or ippe" \
  bash "$src/pipelines/6dof-cube.sh" --method bogus
expect_usage "6dof-cube.sh bad method with files" "iterative, posit, epnp, sqpnp or ippe" \
  bash "$src/pipelines/6dof-cube.sh" "$dir/cube.webm" "$dir/cube.yml" --method bogus
expect_usage "hapticplay old spelling of tau-max" "spelled --tau-max" \
  hapticplay "$dir/cube.webm" --scene 6dof --model "$dir/cube.yml" --taumax 0.1
expect_usage "hapticplay directory" "is a directory, not a video file" hapticplay "$dir"
set -e

# hapticplay sets only what it was given: the rest is the element's default.
hapticplay "$dir/pan.webm" --print-pipeline | grep -q "gaincontrol ! spidarsink" ||
  fail "hapticplay sets gaincontrol properties nobody gave"
hapticplay "$dir/cube.webm" --scene 6dof --model "$dir/cube.yml" --tau-max 0.1 --beta 0.02 --print-pipeline |
  grep -q "gaincontrol beta=0.02 tau-max=0.1 ! spidarsink" || fail "hapticplay 6dof: --beta, --tau-max not passed"
hapticplay --help | grep -q "gaincontrol fmax, default $(gst-inspect-1.0 gaincontrol | sed -n '/^  fmax /,/Default:/s/.*Default: *\([0-9.]*\).*/\1/p')" ||
  fail "hapticplay --help: fmax default is not gaincontrol's"

# The summary is every rendered frame's: its max and mean of |F| (and |T|) are
# the CSV's, to the rounding of the summary.
# summary_matches LOG CSV: |F| max, mean (3 decimals) and |T| max (4) against the CSV.
summary_matches() {
  awk -F, -v logf="$1" 'NR > 1 { f = sqrt($2 * $2 + $3 * $3 + $4 * $4); t = sqrt($5 * $5 + $6 * $6 + $7 * $7)
      if (f > fm) fm = f; if (t > tm) tm = t; s += f; n++ }
    END {
      while ((getline line < logf) > 0) if (line ~ /frames rendered/) summary = line
      if (!match(summary, /max [0-9.]+ N, mean [0-9.]+ N/)) exit 1
      split(substr(summary, RSTART, RLENGTH), w, " ")
      if (w[2] - fm > 0.0006 || fm - w[2] > 0.0006 || w[5] - s / n > 0.0006 || s / n - w[5] > 0.0006) exit 1
      if (match(summary, /T. max [0-9.]+/)) { split(substr(summary, RSTART, RLENGTH), v, " ")
        if (v[3] - tm > 0.00006 || tm - v[3] > 0.00006) exit 1 }
    }' "$2" || { cat "$1"; fail "summary of $1 is not $2: max $(awk -F, 'NR > 1 { f = sqrt($2 * $2 + $3 * $3 + $4 * $4); if (f > m) m = f } END { print m }' "$2")"; }
}
summary_matches "$dir/b.log" "$dir/b.csv"
summary_matches "$dir/k.log" "$dir/k.csv"
summary_matches "$dir/h1.log" "$dir/h1.csv"

# The progress line: a position or duration GStreamer does not know is shown as
# --.--, never as a number (no "-0.00 / 0.00 s").
# The real-time runs print at least one line.
grep -q " s  F = " "$dir/h31.log" || { cat "$dir/h31.log"; fail "hapticplay: no progress line"; }
for log in "$dir/b.log" "$dir/k.log" "$dir/h1.log" "$dir/h31.log" "$dir/h32.log" "$dir/pd.log"; do
  grep " s  F = " "$log" | awk '{ if (!(($1 == "--.--" || $1 ~ /^[0-9]+\.[0-9][0-9]$/) && $2 == "/" &&
      ($3 == "--.--" || ($3 ~ /^[0-9]+\.[0-9][0-9]$/ && $3 > 0)))) exit 1 }' ||
    { cat "$log"; fail "$log: a progress line shows an unknown position as a number"; }
done

# File names with spaces, quotes and non-ASCII, through every script and both
# kinds of pipeline.
odd="$dir/a dir/o'd \"q\" é"
mkdir -p "$odd"
cp "$dir/pan.webm" "$odd/pan \"1\" ü.webm"
cp "$dir/obj.webm" "$odd/obj 2.webm"
cp "$dir/cube.webm" "$odd/cube 3.webm"
cp "$dir/cube.yml" "$odd/cube 3.yml"
for run in "2dof-passive.sh|$odd/pan \"1\" ü.webm|" "3dof-active.sh|$odd/obj 2.webm|" \
    "6dof-cube.sh|$odd/cube 3.webm|$odd/cube 3.yml" "playbin.sh|$odd/pan \"1\" ü.webm|"; do
  script=${run%%|*} rest=${run#*|}
  file=${rest%%|*} model=${rest#*|}
  csv="$odd/o u t \"$script\".csv"
  if [ -n "$model" ]; then
    bash "$src/pipelines/$script" "$file" "$model" --fast --device "record:$csv" >"$dir/q.log" 2>&1 ||
      { cat "$dir/q.log"; fail "$script with odd file names"; }
  else
    bash "$src/pipelines/$script" "$file" --fast --device "record:$csv" >"$dir/q.log" 2>&1 ||
      { cat "$dir/q.log"; fail "$script with odd file names"; }
  fi
  [ "$(wc -l <"$csv")" -gt 10 ] || { cat "$dir/q.log"; fail "$script with odd file names: no forces"; }
done
hapticplay "$odd/pan \"1\" ü.webm" --fast --device sim --record "$odd/r e c.csv" -q ||
  fail "hapticplay --record with odd file names"
rows "$odd/r e c.csv" 20

# The same scene reads the same everywhere: playbin's filter is hapticplay's chain.
hapticplay "$dir/obj.webm" --scene 3dof --print-filter | grep -q "^featuretrack roi-mode=pointer ! flowvelocity ! gaincontrol ! tee" ||
  fail "playbin filter is not the 3dof chain: $(hapticplay "$dir/obj.webm" --scene 3dof --print-filter)"
bash "$src/pipelines/playbin.sh" "$dir/obj.webm" --scene 3dof --fast --device "record:$dir/pe.csv" >"$dir/pe.log" 2>&1 ||
  { cat "$dir/pe.log"; fail "playbin.sh 3dof"; }
grep -q "roi-mode=fixed" "$dir/pe.log" || { cat "$dir/pe.log"; fail "playbin.sh 3dof with record: is not fixed (as hapticplay)"; }
echo "scripts: ok"
