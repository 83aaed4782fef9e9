#!/usr/bin/env bash
# 2DOF passive (thesis 3.1): feel the mean motion of the whole frame.
#   pipelines/2dof-passive.sh [FILE] [--device sim|record:OUT.csv] [--law arctan|linear] [--fast]
# Without FILE, plays a generated sample (a textured plane panning).
# Video on screen (fakesink where there is no display), force on the device.
set -euo pipefail
source "$(dirname "$0")/env.sh"

file="" device="device=sim" law=arctan sync=""
while (($#)); do
  case $1 in
    --device) shift
      case ${1:-} in
        sim) device="device=sim" ;;
        record:?*) device="device=record location=${1#record:}" ;;
        *) echo "2dof-passive: --device is sim or record:OUT.csv" >&2; exit 2 ;;
      esac ;;
    --law) shift; law=${1:-}
      [[ $law == arctan || $law == linear ]] || { echo "2dof-passive: --law is arctan or linear" >&2; exit 2; } ;;
    --fast) sync="sync=false" ;;
    -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
    -*) echo "2dof-passive: unknown option $1" >&2; exit 2 ;;
    *) file=$1 ;;
  esac
  shift
done
if [[ -z $file ]]; then
  file="$root/out/sample-pan.webm"
  [[ -f $file ]] || { mkdir -p "$root/out"; hapticgen --scene pan --frames 150 -o "$file" --truth "${file%.webm}.csv"; }
fi
[[ -r $file ]] || { echo "2dof-passive: cannot read '$file'" >&2; exit 2; }

set -x
gst-launch-1.0 -e filesrc location="$file" ! decodebin ! tee name=t \
  t. ! queue ! $videosink $sync \
  t. ! queue ! featuretrack ! flowvelocity ! gaincontrol method=$law ! spidarsink $device $sync
