#!/usr/bin/env bash
# 3DOF active (thesis 3.2): feel only the object in a square region.
#   pipelines/3dof-active.sh [FILE] [hapticplay options, e.g. --roi-mode pointer|navigation|fixed|lock
#                            --roi X,Y[,SIZE] --device sim|usb|record:OUT.csv --overlay --fast]
# hapticplay --scene 3dof plays it; its pipeline is printed first. The region follows the
# grip with sim/usb (pointer), is fixed (--roi) with record:. Without FILE, plays a
# generated sample (two objects moving opposite ways).
set -euo pipefail
source "$(dirname "$0")/env.sh"
help_if_asked 2,7 "$@"
file=$root/out/sample-objects.webm make_sample=()
if [[ $# -gt 0 && $1 != -* ]]; then file=$1; shift
elif [[ ! -f $file ]]; then make_sample=(hapticgen --scene objects --frames 240 -o "$file" --truth "${file%.webm}.csv")
fi
play "$file" --scene 3dof -- "$@"
