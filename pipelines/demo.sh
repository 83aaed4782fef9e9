#!/usr/bin/env bash
# The main job: installs what is missing, builds, generates sample videos with
# known motion, and plays them while the simulated SPIDAR-G receives the felt
# motion. The terminal shows the force live; out/*.csv record it.
#   1. 2DOF passive (thesis 3.1): a textured plane panning right and up, felt
#      as a steady push right and up.
#   2. 3DOF active (thesis 3.2): two objects moving opposite ways; a scripted
#      hand points the grip at the left object for 2 s (felt: right), then at
#      the other one (felt: left). Without hardware the simulated SPIDAR-G's
#      hand follows out/demo-hand.csv.
# Extra arguments go to hapticplay (e.g. --law linear).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/pipelines/setup.sh"
source "$root/pipelines/env.sh"
mkdir -p "$root/out"
pan="$root/out/sample-pan.webm" objects="$root/out/sample-objects-4s.webm"
if [[ ! -f $pan ]]; then
  echo "==> generating $pan (a textured plane panning at 120 px/s right, 40 px/s up)"
  hapticgen --scene pan --frames 150 -o "$pan" --truth "${pan%.webm}.csv"
fi
if [[ ! -f $objects ]]; then
  echo "==> generating $objects (two textured objects moving opposite ways)"
  hapticgen --scene objects --frames 120 -o "$objects" --truth "${objects%.webm}.csv"
fi
# Grip path (t_s,x_m,y_m,z_m, device frame) over the objects' centres, by the
# inverse of eq. (8a)/(8b) for the 0.12 × 0.152 m G6X3 workspace.
cat >"$root/out/demo-hand.csv" <<'CSV'
t_s,x_m,y_m,z_m
0,0,0,0
0.10,-0.0330,0.0350,0
2.00,0.0006,0.0319,0
2.15,-0.0091,-0.0271,0
4.00,-0.0402,-0.0243,0
CSV

echo "==> 1/2: 2DOF passive, arctan law, simulated SPIDAR-G"
hapticplay "$pan" --device sim --record "$root/out/force-2dof.csv" "$@"
echo "==> 2/2: 3DOF active, the simulated hand points at one object, then the other"
hapticplay "$objects" --scene 3dof --device sim --sim-hand "$root/out/demo-hand.csv" \
  --record "$root/out/force-3dof.csv" "$@"
echo "==> forces recorded in out/force-2dof.csv and out/force-3dof.csv"
