#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for a
# short time on its corpus in the tree. New interesting inputs go to a temp
# dir, not the tree; a crash leaves its input in the build dir and fails, and
# so does a unit that takes over 1 s (-timeout=1): the parsers must finish
# any input in milliseconds.
#   tests/fuzz/run.sh [SECONDS_PER_TARGET] [BUILD_DIR] [TARGET...]
# TARGET: in_packet, model_file, hjif (default all).
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
secs=${1:-20}
out=${2:-$src/build/fuzz}
targets=("${@:3}")
((${#targets[@]})) || targets=(in_packet model_file hjif)
mkdir -p "$out"
# 77: meson's "skipped", so that a build without clang says so instead of failing.
command -v clang++ >/dev/null || { echo "fuzz: clang++ not found, skipped (apt-get install clang libclang-rt-14-dev)" >&2; exit 77; }
cv=(-isystem /usr/include/opencv4)
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I"$src/src")
libs=(-lopencv_core -lopencv_imgproc -lopencv_calib3d)
model_libs=(-lyaml)  # and nlohmann/json, header-only
echo "==> building fuzz targets in $out"
clang++ "${flags[@]}" "${cv[@]}" "$src/tests/fuzz/fuzz_in_packet.cpp" \
  "$src"/src/spidar/{frame_preset,protocol,kinematics}.cpp "$src"/src/geometry/{rotation,vec}.cpp "${libs[@]}" -o "$out/fuzz_in_packet"
clang++ "${flags[@]}" "${cv[@]}" "$src/tests/fuzz/fuzz_model_file.cpp" \
  "$src"/src/pose/{model_file,posit,euler}.cpp "$src"/src/geometry/{rotation,vec}.cpp \
  "${libs[@]}" "${model_libs[@]}" -o "$out/fuzz_model_file"
clang++ "${flags[@]}" "$src/tests/fuzz/fuzz_hjif.cpp" "$src"/src/hjif/{hjif,hjif_json,hmpg}.cpp \
  -o "$out/fuzz_hjif"
status=0
for t in "${targets[@]}"; do
  scratch=$(mktemp -d)
  echo "==> fuzz_$t for ${secs}s (corpus tests/fuzz/corpus/$t)"
  (cd "$out" && ASAN_OPTIONS=detect_leaks=1 ./fuzz_"$t" -max_total_time="$secs" -timeout=1 \
     -print_final_stats=1 "$scratch" "$src/tests/fuzz/corpus/$t" 2>"$out/fuzz_$t.log") || {
    status=1; echo "fuzz_$t FAILED:"; tail -n 40 "$out/fuzz_$t.log"; }
  grep -E "stat::number_of_executed_units|stat::new_units_added|^slowest" "$out/fuzz_$t.log" |
    sed 's/^/   /' || true
  rm -rf "$scratch"
done
exit $status
