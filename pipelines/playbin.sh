#!/usr/bin/env bash
# The haptic chain dropped into an existing player: playbin's video-filter.
#   pipelines/playbin.sh FILE [hapticplay options, e.g. --scene 2dof|3dof|6dof --model MODEL.yml
#                        --roi-mode … --device sim|usb|record:OUT.csv --law arctan|linear --fast]
# hapticplay --playbin plays it; the playbin description is printed first. Any player
# built on playbin (gst-play-1.0, Totem, ...) takes the same video-filter:
# hapticplay FILE --print-filter [options] prints it. --fast: no clock and no audio.
set -euo pipefail
source "$(dirname "$0")/env.sh"
help_if_asked 2,7 "$@"
play --playbin -- "$@"
