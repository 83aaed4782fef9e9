#!/usr/bin/env bash
# 6DOF (thesis 3.3): feel the translation of a known object as force and its
# rotation as torque.
#   pipelines/6dof-cube.sh [FILE MODEL.yml] [hapticplay options, e.g. --method posit|epnp|sqpnp|iterative|ippe
#                          --device sim|record:OUT.csv --law arctan|linear --fast]
# hapticplay --scene 6dof --model MODEL.yml plays it (MODEL.yml or --model); its pipeline
# is printed first.
# Without FILE, plays a generated rotating, translating cube with its model file.
set -euo pipefail
source "$(dirname "$0")/env.sh"
help_if_asked 2,7 "$@"
file=$root/out/sample-cube.webm model=(--model "$root/out/sample-cube.yml") make_sample=()
if [[ $# -gt 0 && $1 != -* ]]; then
  file=$1 model=()
  shift
  if [[ $# -gt 0 && $1 != -* ]]; then model=(--model "$1"); shift; fi
elif [[ ! -f $file || ! -f ${model[1]} ]]; then
  make_sample=(hapticgen --scene cube --frames 90 -o "$file" "${model[@]}" --truth "${file%.webm}.csv")
fi
play "$file" --scene 6dof "${model[@]}" -- "$@"
