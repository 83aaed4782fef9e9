#!/usr/bin/env bash
# 2DOF passive (thesis 3.1): feel the mean motion of the whole frame.
#   pipelines/2dof-passive.sh [FILE] [hapticplay options, e.g. --device record:OUT.csv --law linear --fast]
# hapticplay --scene 2dof plays it; its pipeline is printed first. Without FILE,
# plays a generated sample (a textured plane panning).
set -euo pipefail
source "$(dirname "$0")/env.sh"
help_if_asked 2,5 "$@"
file=$root/out/sample-pan.webm make_sample=()
if [[ $# -gt 0 && $1 != -* ]]; then file=$1; shift
elif [[ ! -f $file ]]; then make_sample=(hapticgen --scene pan --frames 150 -o "$file" --truth "${file%.webm}.csv")
fi
play "$file" --scene 2dof -- "$@"
