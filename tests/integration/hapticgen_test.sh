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

for scene in pan objects rotate zoom cube box; do
  extra=""
  case $scene in cube | box) extra="--model $dir/$scene.yml" ;; esac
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
# The box's model file: up to 170 points from frame 0 (--model-points), 8 px
# apart on the faces, so at 320x240 fewer (48 here), with the pose columns.
rows=$(grep -A1 '^model_points: !!opencv-matrix' "$dir/box.yml" | sed -n 's/ *rows: //p')
[ "${rows:-0}" -ge 30 ] && [ "$rows" -le 170 ] || fail "box: $rows model points, expected 30..170"
head -n 1 "$dir/box.csv" | grep -q ',tx_m,ty_m,tz_m,rx_rad,ry_rad,rz_rad,' || fail "box: no pose columns"
"$gen" --scene box --velocity 1,1 -o "$dir/x.webm" 2>/dev/null && fail "box: --velocity accepted"

# --texture: an image made here (videotestsrc's pattern through pngenc, the
# kind of file a user hands over) as the plane of pan, rotate and zoom.
if command -v gst-launch-1.0 >/dev/null; then
  gst-launch-1.0 -q videotestsrc pattern=pinwheel num-buffers=1 ! video/x-raw,width=200,height=150 ! \
    pngenc ! filesink location="$dir/photo.png" || fail "cannot make the test image"
  for scene in pan rotate zoom; do
    "$gen" --scene "$scene" --texture "$dir/photo.png" --size 320x240 --frames 12 --fps 25 \
      --noise 1 --shot-noise 0.3 --shutter 0.5 -q -o "$dir/t-$scene.webm" --truth "$dir/t-$scene.csv" ||
      fail "texture $scene: hapticgen failed"
    grep -q '^11,440000000,0,' "$dir/t-$scene.csv" || fail "texture $scene: no truth row for frame 11"
    cut -d, -f1-9 "$dir/t-$scene.csv" > "$dir/a.txt"
    cut -d, -f1-9 "$dir/$scene.csv" > "$dir/b.txt"
    cmp -s "$dir/a.txt" "$dir/b.txt" ||
      fail "texture $scene: truth differs from the generated scene's"
    out=$(gst-launch-1.0 -v filesrc location="$dir/t-$scene.webm" ! matroskademux ! vp8dec ! \
      fakesink silent=false 2>&1) || fail "texture $scene: does not decode"
    n=$(printf '%s\n' "$out" | grep -c 'last-message = chain') || true
    [ "$n" -eq 12 ] || fail "texture $scene: decoded $n frames, expected 12"
  done
  head -n 1 "$dir/t-rotate.csv" | grep -q ',rotation_rad_s,zoom_per_s$' || fail "texture rotate: no rate columns"
  for bad in "--scene objects --texture $dir/photo.png -o $dir/x.webm" \
    "--scene pan --texture $dir/none.png -o $dir/x.webm" \
    "--scene pan --texture $dir/t-pan.csv -o $dir/x.webm" \
    "--scene pan --shutter 0.5 -o $dir/x.webm" \
    "--scene pan --texture $dir/photo.png --shutter 2 -o $dir/x.webm"; do
    set +e
    # shellcheck disable=SC2086
    msg=$("$gen" $bad 2>&1)
    rc=$?
    set -e
    [ "$rc" -eq 2 ] || fail "'$bad' exited $rc, expected 2"
    printf '%s' "$msg" | grep -q '^hapticgen: ' || fail "'$bad' gave no message"
  done
fi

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
