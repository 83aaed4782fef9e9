#!/usr/bin/env bash
# Installs what gst-haptic needs on Debian bookworm (when missing), then
# builds it in ./build. Idempotent: a second run only rebuilds what changed.
#   pipelines/setup.sh            build dependencies, runtime plugins, build
#   pipelines/setup.sh --tests    also what the tests need
#   pipelines/setup.sh --report   also gnuplot and gstreamer1.0-libav, for tests/bench/report/report.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

pkgs=(g++ meson ninja-build pkg-config
      libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev
      gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-tools
      libopencv-core-dev libopencv-imgproc-dev libopencv-video-dev libopencv-calib3d-dev
      libopencv-imgcodecs-dev
      libusb-1.0-0-dev nlohmann-json3-dev libyaml-dev libgtest-dev umockdev libumockdev-dev)
if [[ ${1:-} == --tests ]]; then
  pkgs+=(python3 clang libclang-rt-14-dev gnuplot-nox)
fi
if [[ ${1:-} == --report ]]; then
  pkgs+=(gnuplot-nox)
  # The report's real-footage section: opencv-doc's vtest.avi is DivX 3 (avdec_msmpeg4).
  pkgs+=(gstreamer1.0-libav)
fi

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "==> installing ${#missing[@]} Debian packages: ${missing[*]}"
  sudo=()
  [[ $(id -u) -eq 0 ]] || sudo=(sudo)
  "${sudo[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "==> Debian packages: all present"
fi

if [[ ! -f build/build.ninja ]]; then
  echo "==> configuring build/"
  meson setup build
fi
echo "==> building (ninja -C build)"
ninja -C build
