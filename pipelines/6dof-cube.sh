#!/usr/bin/env bash
# 6DOF (thesis 3.3): feel the translation of a known object as force and its
# rotation as torque.
#   pipelines/6dof-cube.sh [FILE MODEL.yml] [--method posit|epnp|sqpnp|iterative|ippe]
#                          [--device sim|record:OUT.csv] [--law arctan|linear] [--fast]
# Without FILE, plays a generated rotating, translating cube with its model file.
set -euo pipefail
source "$(dirname "$0")/env.sh"

file="" model="" method=posit device="device=sim" law=arctan sync=""
while (($#)); do
  case $1 in
    --method) shift; method=${1:-} ;;
    --device) shift
      case ${1:-} in
        sim) device="device=sim" ;;
        record:?*) device="device=record location=${1#record:}" ;;
        *) echo "6dof-cube: --device is sim or record:OUT.csv" >&2; exit 2 ;;
      esac ;;
    --law) shift; law=${1:-} ;;
    --fast) sync="sync=false" ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    -*) echo "6dof-cube: unknown option $1" >&2; exit 2 ;;
    *) if [[ -z $file ]]; then file=$1; else model=$1; fi ;;
  esac
  shift
done
if [[ -z $file ]]; then
  file="$root/out/sample-cube.webm" model="$root/out/sample-cube.yml"
  [[ -f $file && -f $model ]] || { mkdir -p "$root/out"; hapticgen --scene cube --frames 90 -o "$file" --model "$model" --truth "${file%.webm}.csv"; }
fi
[[ -r $file ]] || { echo "6dof-cube: cannot read '$file'" >&2; exit 2; }
[[ -n $model && -r $model ]] || { echo "6dof-cube: give the model file after the video" >&2; exit 2; }

set -x
gst-launch-1.0 -e filesrc location="$file" ! decodebin ! tee name=t \
  t. ! queue ! $videosink $sync \
  t. ! queue ! featuretrack model-file="$model" ! posit-pose model-file="$model" method=$method \
  ! gaincontrol method=$law ! spidarsink $device $sync
