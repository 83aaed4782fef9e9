#!/usr/bin/env bash
# The main job: installs what is missing, builds, generates a sample video
# with known motion, and plays it while the simulated SPIDAR-G receives the
# felt motion. The terminal shows the force live; out/force.csv records it.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/pipelines/setup.sh"
source "$root/pipelines/env.sh"
mkdir -p "$root/out"
sample="$root/out/sample-objects.webm"
if [[ ! -f $sample ]]; then
  echo "==> generating $sample (two textured objects moving opposite ways over a textured background)"
  hapticgen --scene objects --frames 240 -o "$sample" --truth "${sample%.webm}.csv"
fi
echo "==> playing it: 2DOF passive, arctan law, simulated SPIDAR-G"
hapticplay "$sample" --device sim --record "$root/out/force.csv" "$@"
echo "==> forces recorded in out/force.csv ($(($(wc -l < "$root/out/force.csv") - 1)) frames)"
