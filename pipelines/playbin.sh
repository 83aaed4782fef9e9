#!/usr/bin/env bash
# The haptic chain dropped into an existing player: playbin's video-filter.
#   pipelines/playbin.sh FILE [--scene 2dof|3dof|6dof] [--model MODEL.yml] [--roi-mode fixed|pointer|navigation]
#                        [--device sim|usb|record:OUT.csv] [--law arctan|linear] [--fast]
# Any player built on playbin (gst-play-1.0, Totem, ...) takes the same video-filter.
# The description ends with the tee's video branch (tee name=ht ... ht. ! queue): a bin
# from a description ghosts only its first unlinked pads, so that queue is the filter's src.
# The queue before spidarsink is what keeps preroll from stalling: without it the tee blocks
# in spidarsink's preroll and the video sink never gets its first frame (async=false does
# not help then). With it, spidarsink's default async=true prerolls, pauses, seeks and ends.
# --fast: no clock and no audio (flags=video), as fast as the machine goes.
set -euo pipefail
source "$(dirname "$0")/env.sh"

file="" scene=2dof model="" mode="" device="device=sim" law=arctan sync="" flags=""
while (($#)); do
  case $1 in
    --scene) shift; scene=${1:-}
      [[ $scene == 2dof || $scene == 3dof || $scene == 6dof ]] ||
        { echo "playbin: --scene is 2dof, 3dof or 6dof" >&2; exit 2; } ;;
    --model) shift; model=${1:-} ;;
    --roi-mode) shift; mode=${1:-}
      [[ $mode == fixed || $mode == pointer || $mode == navigation ]] ||
        { echo "playbin: --roi-mode is fixed, pointer or navigation" >&2; exit 2; } ;;
    --device) shift
      case ${1:-} in
        sim|usb) device="device=$1" ;;
        record:?*) device="device=record location=\\\"${1#record:}\\\"" ;;
        *) echo "playbin: --device is sim, usb or record:OUT.csv" >&2; exit 2 ;;
      esac ;;
    --law) shift; law=${1:-}
      [[ $law == arctan || $law == linear ]] || { echo "playbin: --law is arctan or linear" >&2; exit 2; } ;;
    --fast) sync="sync=false" flags="flags=video" ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    -*) echo "playbin: unknown option $1" >&2; exit 2 ;;
    *) file=$1 ;;
  esac
  shift
done
[[ -n $file ]] || { echo "playbin: which video? give a FILE" >&2; exit 2; }
[[ -r $file ]] || { echo "playbin: cannot read '$file'" >&2; exit 2; }
[[ $scene == 3dof || -z $mode ]] || { echo "playbin: --roi-mode is for --scene 3dof" >&2; exit 2; }

case $scene in
  2dof) track="featuretrack ! flowvelocity" ;;
  3dof) track="featuretrack roi-mode=${mode:-fixed} ! flowvelocity" ;;
  6dof) [[ -n $model && -r $model ]] || { echo "playbin: --scene 6dof needs --model MODEL.yml" >&2; exit 2; }
        track="featuretrack model-file=\\\"$model\\\" ! posit-pose model-file=\\\"$model\\\"" ;;
esac

# file:// URI of the absolute path: unreserved characters kept, every other byte %-escaped.
file_uri() {
  local LC_ALL=C path c hex u=file:// i
  path=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
  for ((i = 0; i < ${#path}; i++)); do
    c=${path:i:1}
    case $c in
      [A-Za-z0-9/._~-]) u+=$c ;;
      *) printf -v hex '%%%02X' "'$c"; u+=$hex ;;
    esac
  done
  echo "$u"
}
uri=$(file_uri "$file")

# The filter is one quoted value: gst-launch-1.0 re-parses it as a bin, so the file names
# in it are quoted once more (\"...\") to keep their spaces.
# Where there is no display, fakesink for the picture, keeping time unless --fast.
sinks=()
if [[ $videosink == fakesink ]]; then
  sinks=("video-sink=fakesink ${sync:-sync=true}")
fi

set -x
gst-launch-1.0 -e playbin uri="$uri" $flags "${sinks[@]}" \
  video-filter="\"$track ! gaincontrol method=$law ! tee name=ht ht. ! queue ! spidarsink $device $sync ht. ! queue\""
