#!/usr/bin/env bash
# Sourced by the scripts in pipelines/: use the plugin and tools of ./build.
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export GST_PLUGIN_PATH="$root/build/gst/elements${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
export PATH="$root/build/gst/tools:$PATH"

# play SCENE_ARGS... -- ARGS...: the scene's pipeline as hapticplay builds it
# (hapticplay --print-pipeline, which checks the options and opens no file),
# then the sample (make_sample, when set), then hapticplay plays it. Every
# option is hapticplay's: hapticplay --help.
play() {
  local scene=() desc
  while [[ $1 != -- ]]; do scene+=("$1"); shift; done
  shift
  desc=$(hapticplay --print-pipeline "${scene[@]}" "$@")
  echo "==> pipeline: $desc"
  if [[ -n ${make_sample:-} ]]; then mkdir -p "$root/out" && "${make_sample[@]}"; fi
  exec hapticplay "${scene[@]}" "$@"
}

# help_if_asked LINES ARGS...: the script's header and hapticplay's options.
help_if_asked() {
  local lines=$1 script=$0 a
  shift
  for a; do
    if [[ $a == -h || $a == --help ]]; then
      sed -n "${lines}p" "$script"
      hapticplay --help
      exit 0
    fi
  done
}
