#!/bin/sh
# hapticgen end to end: every scene writes a decodable WebM with the right
# number of frames and timestamps, its truth CSV and (cube) model file; bad
# arguments fail with status 2 and a message.
# usage: hapticgen_check.sh /path/to/hapticgen
set -eu
gen=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

for scene in pan objects rotate zoom cube; do
  extra=""
  [ "$scene" = cube ] && extra="--model $dir/$scene.yml"
  # shellcheck disable=SC2086
  "$gen" --scene "$scene" --size 320x240 --frames 12 --fps 25 --noise 1 -q \
    -o "$dir/$scene.webm" --truth "$dir/$scene.csv" $extra || fail "$scene: hapticgen failed"
  [ -s "$dir/$scene.webm" ] || fail "$scene: empty video"
  head -n 1 "$dir/$scene.csv" | grep -q '^frame,pts_ns,object,vx_px_s,vy_px_s,x_px,y_px,w_px,h_px' ||
    fail "$scene: bad truth header"
  grep -q '^11,440000000,' "$dir/$scene.csv" || fail "$scene: no row for frame 11 at 440 ms"
  if command -v gst-launch-1.0 >/dev/null; then
    # Decodes, and the last buffer has the PTS of frame 11 (440 ms at 25 fps).
    out=$(gst-launch-1.0 -v filesrc location="$dir/$scene.webm" ! matroskademux ! vp8dec ! \
      fakesink silent=false 2>&1) || fail "$scene: does not decode"
    n=$(printf '%s\n' "$out" | grep -c 'last-message = chain') || true
    [ "$n" -eq 12 ] || fail "$scene: decoded $n frames, expected 12"
    printf '%s\n' "$out" | grep 'last-message = chain' | tail -n 1 | grep -q 'pts: 0:00:00.440000000' ||
      fail "$scene: last PTS is not 0:00:00.44"
  fi
done
grep -q '^model_points: !!opencv-matrix' "$dir/cube.yml" || fail "cube: no model_points"
grep -q '^image_points: !!opencv-matrix' "$dir/cube.yml" || fail "cube: no image_points"
grep -q '^focal_length:' "$dir/cube.yml" || fail "cube: no focal_length"
head -n 1 "$dir/cube.csv" | grep -q ',tx_m,ty_m,tz_m,rx_rad,ry_rad,rz_rad,' || fail "cube: no pose columns"

for bad in "--scene nope -o $dir/x.webm" "--scene pan" "--scene pan -o $dir/x.webm --fps 0" \
  "--scene pan -o $dir/x.webm --size 12x12" "--scene pan -o $dir/x.webm --model $dir/m.yml"; do
  set +e
  # shellcheck disable=SC2086
  msg=$("$gen" $bad 2>&1)
  rc=$?
  set -e
  [ "$rc" -eq 2 ] || fail "'$bad' exited $rc, expected 2"
  printf '%s' "$msg" | grep -q '^hapticgen: ' || fail "'$bad' gave no message"
done
echo "hapticgen: all scenes OK"
