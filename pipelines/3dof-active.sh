#!/usr/bin/env bash
# 3DOF active (thesis 3.2): feel only the object in a square region.
#   pipelines/3dof-active.sh [FILE] [--roi-mode pointer|navigation|fixed] [--roi X,Y[,SIZE]]
#                            [--device sim|usb|record:OUT.csv] [--law arctan|linear] [--overlay] [--fast]
# pointer (default with sim/usb): the grip picks the region, z its size; navigation: the mouse
# on the video window, wheel for the size; fixed (default with record:): --roi, fractions.
# Without FILE, plays a generated sample (two objects moving opposite ways).
# featuretrack is before the tee, so spidarsink's pointer and the window's mouse reach it.
set -euo pipefail
source "$(dirname "$0")/env.sh"

file="" mode="" roi="" device="device=sim" law=arctan overlay="" sync="" vsync=""
have_device=1
while (($#)); do
  case $1 in
    --roi-mode) shift; mode=${1:-}
      [[ $mode == pointer || $mode == navigation || $mode == fixed ]] ||
        { echo "3dof-active: --roi-mode is pointer, navigation or fixed" >&2; exit 2; } ;;
    --roi) shift
      IFS=, read -r x y size <<<"${1:-}"
      [[ -n $x && -n $y ]] || { echo "3dof-active: --roi is X,Y or X,Y,SIZE (fractions)" >&2; exit 2; }
      roi="roi-x=$x roi-y=$y${size:+ roi-size=$size}" ;;
    --device) shift
      case ${1:-} in
        sim|usb) device="device=$1" have_device=1 ;;
        record:?*) device="device=record location=${1#record:}" have_device=0 ;;
        *) echo "3dof-active: --device is sim, usb or record:OUT.csv" >&2; exit 2 ;;
      esac ;;
    --law) shift; law=${1:-}
      [[ $law == arctan || $law == linear ]] || { echo "3dof-active: --law is arctan or linear" >&2; exit 2; } ;;
    --overlay) overlay="hapticoverlay !" ;;
    --fast) sync="sync=false" ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    -*) echo "3dof-active: unknown option $1" >&2; exit 2 ;;
    *) file=$1 ;;
  esac
  shift
done
if [[ -z $file ]]; then
  file="$root/out/sample-objects.webm"
  [[ -f $file ]] || { mkdir -p "$root/out"; hapticgen --scene objects --frames 240 -o "$file" --truth "${file%.webm}.csv"; }
fi
[[ -r $file ]] || { echo "3dof-active: cannot read '$file'" >&2; exit 2; }

explicit=${mode:+1}
if [[ -z $mode ]]; then
  if ((have_device)); then mode=pointer; else mode=fixed; fi
fi
if [[ $mode == pointer ]] && ((!have_device)); then
  echo "3dof-active: --roi-mode pointer needs a device (sim or usb) to report the grip" >&2; exit 2
fi
if [[ $mode == navigation && $videosink == fakesink ]]; then
  echo "3dof-active: --roi-mode navigation needs the video window (there is no display)" >&2; exit 2
fi
# This featuretrack may not have the mode yet: say so, and use a fixed region when it was the default.
if ! gst-inspect-1.0 featuretrack 2>/dev/null | grep -q "): $mode "; then
  if [[ -n $explicit ]]; then
    echo "3dof-active: featuretrack of this build has no roi-mode=$mode" >&2; exit 2
  fi
  echo "3dof-active: featuretrack of this build has no roi-mode=$mode; using a fixed region" >&2
  mode=fixed
fi
if [[ -n $overlay ]] && ! gst-inspect-1.0 hapticoverlay >/dev/null 2>&1; then
  echo "3dof-active: --overlay needs the hapticoverlay element, which this build does not have" >&2; exit 2
fi
# fakesink stands in for the display and keeps time like it (its default is sync=false).
if [[ -n $sync ]]; then vsync=$sync; elif [[ $videosink == fakesink ]]; then vsync="sync=true"; fi

set -x
gst-launch-1.0 -e filesrc location="$file" ! decodebin \
  ! featuretrack roi-mode=$mode $roi ! flowvelocity ! gaincontrol method=$law ! tee name=t \
  t. ! queue ! $overlay $videosink $vsync \
  t. ! queue ! spidarsink $device $sync
