#!/usr/bin/env bash
# Sourced by the scripts in pipelines/: use the plugin and tools of ./build.
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export GST_PLUGIN_PATH="$root/build/gst/elements${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
export PATH="$root/build/gst/tools:$PATH"
# Elements whose output is only for the eye, where there is no display.
if [[ -n ${DISPLAY:-}${WAYLAND_DISPLAY:-} ]]; then
  videosink="videoconvert ! autovideosink"
else
  videosink="fakesink"
fi
