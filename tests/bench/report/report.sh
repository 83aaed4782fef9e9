#!/usr/bin/env bash
# Error against run time: measures every estimator and the whole
# chain on generated scenes with ground truth and writes DIR/REPORT.md with
# tables, the CSV files beside it and PNG plots (gnuplot).
#   tests/bench/report/report.sh [--quick] [--out DIR] [--build-dir B] [--no-build]
#     --quick      small grids, 640x480 only (CI; under 2 minutes)
#     --out DIR    where the report goes (default: report/ at the repo root)
#     --build-dir  the meson build to use (default: build/; set up if missing)
#     --no-build   use the build as it is (the meson test does)
#     --render-only  no measuring: plots and REPORT.md from the CSV files in DIR
#     --clips DIR  opencv-doc's examples/data (real clips and photographs) for
#                  the real-footage section; default: $HAPTIC_OPENCV_DOC, else
#                  the cache ${XDG_CACHE_HOME:-~/.cache}/gst-haptic/opencv-doc,
#                  which the full report fills with `apt-get download opencv-doc`
#                  (quick: only when cached; offline: the section says it skipped)
# Needs gnuplot and gstreamer1.0-libav: pipelines/setup.sh --report installs them.
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
out="$root/report" build="$root/build" quick="" no_build="" render_only="" clips=${HAPTIC_OPENCV_DOC:-}
while (($#)); do
  case $1 in
    --quick) quick=--quick ;;
    --out) shift; out=${1:?--out needs a directory} ;;
    --build-dir) shift; build=${1:?--build-dir needs a directory} ;;
    --no-build) no_build=1 ;;
    --render-only) render_only=1 ;;
    --clips) shift; clips=${1:?--clips needs a directory} ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "report.sh: unknown option $1 (--help lists them)" >&2; exit 2 ;;
  esac
  shift
done
command -v gnuplot >/dev/null || {
  echo "report.sh: gnuplot not found: run pipelines/setup.sh --report (or apt-get install gnuplot-nox)" >&2
  exit 1
}
mkdir -p "$out"
out=$(cd "$out" && pwd)
build=$(cd "$(dirname "$build")" && pwd)/$(basename "$build")

servo_s=5; [[ -n $quick ]] && servo_s=2
mode=default; [[ -n $quick ]] && mode=quick
if [[ -z $render_only ]]; then
targets=(tests/bench/report/bench-report gst/elements/libgsthaptic.so gst/tools/hapticgen
         tests/bench/spidar/bench-spidar)
if [[ -z $no_build ]]; then
  [[ -f $build/build.ninja ]] || meson setup "$build" "$root"
  ninja -C "$build" "${targets[@]}"
fi
for t in "${targets[@]}"; do
  [[ -e $build/$t ]] || { echo "report.sh: $build/$t is missing (build it, or drop --no-build)" >&2; exit 1; }
done

# bench-report loads the plugin of the build it is in, in a registry of its
# own (tests/bench/pipeline_run.h): that build is $build.
export HAPTIC_BUILD_ROOT="$build"
bench="$build/tests/bench/report/bench-report"

load_start=$(cut -d' ' -f1-3 /proc/loadavg)
t_all=$(date +%s)
declare -A took
section() {  # name, command...
  local name=$1 t0; shift
  t0=$(date +%s)
  echo "==> $name" >&2
  "$@"
  took[$name]=$(( $(date +%s) - t0 ))
}
# Real footage: opencv-doc's clips and photographs (examples/data).
cache=${XDG_CACHE_HOME:-$HOME/.cache}/gst-haptic/opencv-doc
data_rel=usr/share/doc/opencv-doc/examples/data
real_status=""
if [[ -z $clips && -f $cache/$data_rel/vtest.avi ]]; then
  clips=$cache/$data_rel
  real_status="from the cache ($cache)"
elif [[ -z $clips && -n $quick ]]; then
  real_status="skipped: the quick report never downloads, and opencv-doc is not in $cache (a full report, or --clips DIR, fills it)"
elif [[ -z $clips ]]; then
  echo "==> fetching opencv-doc (apt-get download) into $cache" >&2
  mkdir -p "$cache"
  if (cd "$cache" && timeout 300 apt-get download -q opencv-doc >&2 && deb=$(ls opencv-doc_*.deb | head -n 1) &&
      dpkg-deb --fsys-tarfile "$deb" | tar -x "./$data_rel" && rm -f "$deb"); then
    clips=$cache/$data_rel
    real_status="fetched by \`apt-get download opencv-doc\` into $cache"
  else
    real_status="skipped: \`apt-get download opencv-doc\` failed (offline?); pass --clips DIR or set HAPTIC_OPENCV_DOC"
  fi
else
  real_status="from $clips"
fi
if [[ -n $clips && ! -f $clips/vtest.avi ]]; then
  real_status="skipped: $clips has no vtest.avi (it should be opencv-doc's examples/data)"
  clips=""
fi
if [[ -n $clips ]] && ! gst-inspect-1.0 avdec_msmpeg4 >/dev/null 2>&1; then
  real_status="$real_status; vtest.avi is DivX 3 and avdec_msmpeg4 is missing (gstreamer1.0-libav: pipelines/setup.sh --report), so it is skipped"
fi
echo "==> real footage: $real_status" >&2
clips_arg=(); [[ -n $clips ]] && clips_arg=(--clips "$clips")
rm -f "$out"/real_*.csv "$out"/motion_texture*.csv
section gain "$bench" gain --out "$out" $quick
section pose "$bench" pose --out "$out" $quick
section motion "$bench" motion --out "$out" $quick "${clips_arg[@]}"
section chain "$bench" chain --out "$out" $quick --hapticgen "$build/gst/tools/hapticgen" \
  --media "$out/media"
took[real]=0
if [[ -n $clips ]]; then section real "$bench" real --out "$out" $quick --clips "$clips"; fi
section servo bash -c "'$build/tests/bench/spidar/bench-spidar' --seconds $servo_s > '$out/spidar.txt'"
awk 'BEGIN{print "key,value"} /^servo_|^machine_load/ {k=$1; $1=""; sub(/^ /,""); gsub(/,/,";"); print k "," $0}' \
  "$out/spidar.txt" > "$out/servo.csv"
load_end=$(cut -d' ' -f1-3 /proc/loadavg)

total_s=$(( $(date +%s) - t_all ))
# What the report says about the run, kept for --render-only.
cat > "$out/run.env" <<EOF
mode=$mode servo_s=$servo_s total_s=$total_s made_utc="$(date -u '+%Y-%m-%d %H:%M UTC')"
load_start="$load_start" load_end="$load_end"
took_gain=${took[gain]} took_pose=${took[pose]} took_motion=${took[motion]} took_chain=${took[chain]} took_servo=${took[servo]} took_real=${took[real]}
EOF
printf 'real_status=%q\n' "$real_status" >> "$out/run.env"
fi
[[ -f $out/run.env ]] || { echo "report.sh: no measurements in $out (run without --render-only)" >&2; exit 1; }
# shellcheck disable=SC1091
. "$out/run.env"
[[ $mode == quick ]] && quick=--quick

# --- plots -------------------------------------------------------------------
sizes=$(awk -F, 'NR>1 && !s[$1]++ {print $1}' "$out/motion_configs.csv")
plot_common='set terminal pngcairo size 960,640 font "sans,11"; set datafile separator ","; set key outside right top; set grid'
for s in $sizes; do
  for metric in median p95; do
    if [[ $metric == median ]]; then e=8 fr=20; else e=9 fr=21; fi
    gnuplot <<EOF
$plot_common
set output "$out/motion_${metric}_$s.png"
set title "Region velocity error ($metric) against run time, $s (one thread)"
set logscale x; set logscale y
set xlabel "ms per frame (median of runs; bars: min–max)"; set ylabel "$metric relative error"
f="$out/motion_configs.csv"
plot f using (strcol(1) eq "$s" && strcol(2) eq "lk" ? \$14 : 1/0):(\$$e > 1e-4 ? \$$e : 1e-4):15:16 with xerrorbars pt 7 ps 0.9 lc rgb "#7a9cc6" title "LK grid", \\
     f using (strcol(1) eq "$s" && strcol(2) eq "dis" ? \$14 : 1/0):(\$$e > 1e-4 ? \$$e : 1e-4):15:16 with xerrorbars pt 5 ps 1.2 lc rgb "#d95f02" title "DIS", \\
     f using (strcol(1) eq "$s" && strcol(2) eq "farneback" ? \$14 : 1/0):(\$$e > 1e-4 ? \$$e : 1e-4):15:16 with xerrorbars pt 9 ps 1.4 lc rgb "#1b9e77" title "Farneback", \\
     "< awk -F, '\$1==\"$s\" && \$$fr==1' $out/motion_configs.csv | sort -t, -k14,14g" using 14:(\$$e > 1e-4 ? \$$e : 1e-4) with linespoints lw 2 pt 6 ps 1.6 lc rgb "black" title "Pareto front ($metric)", \\
     "< awk -F, '\$1==\"$s\" && (\$$fr==1 || \$2!=\"lk\")' $out/motion_configs.csv" using 14:(\$$e > 1e-4 ? \$$e : 1e-4):3 with labels offset 0,1 font "sans,8" notitle
EOF
  done
done
gnuplot <<EOF
$plot_common
set output "$out/gain.png"
set title "gaincontrol's force against image velocity (fmax = 2 N), read from its GstHapticForceMeta"
set xlabel "image velocity (px/s)"; set ylabel "force x (N)"
set key inside left top
f="$out/gain_curves.csv"
plot f using 1:2 with lines lw 2 title "arctan α = 0.001", \
     f using 1:3 with lines lw 2 title "arctan α = 0.01 (default)", \
     f using 1:4 with lines lw 2 title "arctan α = 0.1", \
     f using 1:5 with lines lw 2 dt 2 title "linear, Vmax(T) = 600 px/s"
EOF
sigma_plot=1.0
gnuplot <<EOF
$plot_common
set output "$out/pose.png"
set title "Pose: rotation error against time, σ = $sigma_plot px, all model points"
set logscale x
set xlabel "µs per frame (estimate + velocity, median of runs; bars: min–max)"; set ylabel "median rotation error (deg)"
f="< awk -F, 'NR>1 && \$3==\"$sigma_plot\" && \$4>=27' $out/pose.csv"
plot f using (strcol(2) eq "no" ? \$14 : 1/0):5:15:16 with xerrorbars pt 7 ps 1.2 title "method", \
     f using (strcol(2) eq "yes" ? \$14 : 1/0):5:15:16 with xerrorbars pt 5 ps 1.2 title "method + refine", \
     f using (strcol(2) eq "no" ? \$14 : 1/0):5:1 with labels offset 0,1 font "sans,9" notitle
EOF

# Real footage: |F| per frame, one line per estimator at the default win-size
# (and method=dis when measured), the cuts as dashed lines.
real_plots=()
if [[ -f $out/real_clips.csv ]] && (($(wc -l < "$out/real_clips.csv") > 1)); then
  rdef_win=$(awk -F, 'NR > 1 && $7 == 1 {print $6; exit}' "$out/real_clips.csv")
  rm -f "$out"/real_plot_*.dat
  n_plot=0
  while IFS='|' read -r clip region png; do
    grep -q "^$clip,$region," "$out/real_clips.csv" || continue
    plot_lines="" k=0
    while IFS= read -r v; do
      k=$((k + 1))
      dat="$out/real_plot_${n_plot}_$k.dat"
      awk -F, -v c="$clip" -v r="$region" -v v="$v" '$1 == c && $2 == r && $3 == v {print $4 "," $5}' \
        "$out/real_forces.csv" > "$dat"
      plot_lines+="${plot_lines:+, }'$dat' using 1:2 with lines lw 1.5 title '$v'"
    done < <(awk -F, -v c="$clip" -v r="$region" -v w="$rdef_win" \
      'NR > 1 && $1 == c && $2 == r && ($6 == w || $5 == "dis") {print $3}' "$out/real_clips.csv")
    arrows=$(awk -F, -v c="$clip" 'NR > 1 && $1 == c && !seen[$3]++ {print "set arrow from " $3 ", graph 0 to " $3 ", graph 1 nohead dt 2 lc rgb \"gray40\""}' "$out/real_cuts.csv")
    gnuplot <<GP
$plot_common
set output "$out/$png"
set title "|F| per frame, $clip, $region (2DOF chain, arctan, fmax = 2 N); dashed: cuts"
set xlabel "frame"; set ylabel "|F| (N)"; set yrange [0:2.1]
set key inside left top
$arrows
plot $plot_lines
GP
    real_plots+=("$png|$clip, $region")
    n_plot=$((n_plot + 1))
  done <<'LIST'
Megamind.avi|whole frame|real_megamind.png
vtest.avi|grass (low texture)|real_vtest_grass.png
LIST
  rm -f "$out"/real_plot_*.dat
fi

# --- the report ----------------------------------------------------------------
# csv_md FILE FILTER COLUMNS HEADERS: a markdown table of the named columns
# (by header name; "name%" shows the value as a percentage) of the rows
# matching FILTER ("col=value&col=value", empty: every row).
csv_md() {
  awk -F, -v filter_cols="$3" -v headers="$4" -v filter="$2" '
    NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i
              n = split(filter_cols, cols, " "); split(headers, hs, "|")
              line = "|"; sep = "|"
              for (k = 1; k <= n; k++) { line = line " " hs[k] " |"; sep = sep "---|" }
              print line; print sep; next }
    { ok = 1
      m = split(filter, conds, "&")
      for (j = 1; j <= m; j++) { split(conds[j], f, "="); if ($c[f[1]] != f[2]) ok = 0 }
      if (!ok) next
      line = "|"
      for (k = 1; k <= n; k++) {
        name = cols[k]; pct = sub(/%$/, "", name)
        v = $c[name]; if (pct) v = sprintf("%.2f", 100 * v)
        line = line " " v " |"
      }
      print line }' "$1"
}

default_label=$(awk -F, '$2 == "featuretrack default" {print $3; exit}' "$out/motion_summary.csv")
rows() { [[ -f $1 ]] && (($(wc -l < "$1") > 1)); }
clips_used=""; if rows "$out/real_clips.csv" || rows "$out/motion_texture.csv"; then clips_used=1; fi
# Why the default is what it is: the comparison of section 6, in words.
default_note=$(awk -F, -v def="$default_label" '
  $3 ~ /^lk f200 w(11|21) l3 m100$/ && $1 == "640x480" { m[$3] = $8; p[$3] = $9; t[$3] = $14 }
  END { a = "lk f200 w11 l3 m100"; b = "lk f200 w21 l3 m100"
    if (!(a in m) || !(b in m)) exit
    printf "At 640×480, w11 against w21: median error %.2f %% against %.2f %%, p95 %.2f %% against %.2f %%, %.2f against %.2f ms a frame. The default is %s.", 100 * m[a], 100 * m[b], 100 * p[a], 100 * p[b], t[a], t[b], def }' "$out/motion_configs.csv")
machine_model=$(lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print $2; exit}')
cores=$(nproc)
mem=$(awk '/MemTotal/ {printf "%.1f GiB", $2 / 1048576}' /proc/meminfo)
os=$( (. /etc/os-release && echo "$PRETTY_NAME") )
kernel=$(uname -r)
opencv=$(dpkg-query -W -f='${Version}' libopencv-core-dev 2>/dev/null || echo "?")
gst=$(pkg-config --modversion gstreamer-1.0 2>/dev/null || echo "?")
commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo "?")
dirty=$(git -C "$root" status --porcelain --untracked-files=no 2>/dev/null | grep -q . && echo " (with local changes)" || true)

# The Pareto findings, per size, from motion_configs.csv (columns: 1 size,
# 2 method, 3 label, 8 rel_err_median, 9 p95, 14 ms one thread, 20/21 fronts).
findings=$(for s in $sizes; do
  front=$(awk -F, -v s="$s" 'NR > 1 && $1 == s && $20 == 1 {print $14 "," $3 "," $8}' "$out/motion_configs.csv" \
    | sort -t, -k1,1g | awk -F, '{printf "%s%s (%.2f ms, %.2f %%)", (NR > 1 ? "; " : ""), $2, $1, 100 * $3}')
  dense=$(awk -F, -v s="$s" 'NR > 1 && $1 == s && $20 == 1 && $2 != "lk" {printf "%s%s from %.2f ms at %.2f %% median error", (n++ ? "; " : ""), $3, $14, 100 * $8}' "$out/motion_configs.csv")
  dense95=$(awk -F, -v s="$s" 'NR > 1 && $1 == s && $21 == 1 && $2 != "lk" {printf "%s%s (%.2f ms, p95 %.2f %%)", (n++ ? "; " : ""), $3, $14, 100 * $9}' "$out/motion_configs.csv")
  echo "- **$s**, the front on the median error, fastest first: $front."
  if [[ -n $dense ]]; then
    echo "  - A dense method wins a region of this front: $dense (every LK setting at least as accurate is slower)."
  else
    echo "  - No dense method is on this front: at every accuracy a dense method reaches, an LK setting is faster."
  fi
  if [[ -n $dense95 ]]; then
    echo "  - On the p95 front (tail errors): $dense95."
  fi
done)
dense_median=$(awk -F, 'NR > 1 && $2 != "lk" && $20 == 1 {print $3}' "$out/motion_configs.csv" | sort -u | paste -sd, - | sed 's/,/, /g')
tail_compare=$(awk -F, 'NR > 1 && $2 == "lk" && (!($1 in lk) || $9 < lk[$1]) {lk[$1] = $9}
  NR > 1 && $2 != "lk" && $21 == 1 {d[$1] = d[$1] sprintf("%s%s %.2f %% in %.1f ms", (d[$1] != "" ? ", " : ""), $3, 100 * $9, $14)}
  END {for (s in d) printf "%s%s: %s against the best LK setting'"'"'s %.2f %%", (n++ ? "; " : ""), s, d[s], 100 * lk[s]}' "$out/motion_configs.csv")
dense_p95=$(awk -F, 'NR > 1 && $2 != "lk" && $21 == 1 {print $3}' "$out/motion_configs.csv" | sort -u | paste -sd, - | sed 's/,/, /g')

{
  echo "# Error against run time"
  echo
  echo "Made by \`tests/bench/report/report.sh${quick:+ --quick}\` ($mode run, $total_s s) on $made_utc, commit $commit$dirty."
  echo
  echo "| machine | |"
  echo "|---|---|"
  echo "| CPU | $machine_model, $cores cores |"
  echo "| memory | $mem |"
  echo "| OS | $os, Linux $kernel |"
  echo "| OpenCV / GStreamer | $opencv / $gst |"
  echo "| load average (1, 5, 15 min) | at start $load_start, at end $load_end |"
  echo
  echo "Section times: gain $took_gain s, pose $took_pose s, motion $took_motion s, chain $took_chain s, servo $took_servo s, real footage ${took_real:-0} s."
  echo "Timings are medians of repeated runs with the min–max spread beside them; each ratio is"
  echo "against its baseline measured in the same run. A load average above $cores means other"
  echo "programs shared the CPU: the spreads show how much."
  echo
  echo "## Summary"
  echo
  csv_md "$out/motion_summary.csv" "" "size what label rel_err_median% rel_err_p95% ang_err_median_deg ms_1thread_median ms_1thread_min ms_1thread_max ms_threads_median on_front" \
    "size|what|setting|median rel. error %|p95 rel. error %|median angle °|ms/frame 1 thread|min|max|ms/frame default threads|on the front"
  echo
  csv_md "$out/chain.csv" "" "size pipeline fps_median fps_min fps_max ratio_median" \
    "size|pipeline|frames/s|min|max|ratio to decode only"
  echo
  echo "## 1. Motion estimation"
  echo
  echo "Scenes (src/synth, exact truth): pan (whole frame, 2DOF), objects (the selected object's box),"
  echo "rotate and zoom (a fixed off-centre square of 0.3 of the height, 3DOF), and pan with noise"
  echo "σ = 2, 4, 8 grey levels, Gaussian blur σ = 2 px and an illumination drift of 60 grey levels/s"
  echo "(quick: pan, objects, rotate, zoom, noise 8). Error per frame: |V − V_true| / |V_true| of the region"
  echo "velocity and the angle between them; a frame without an estimate counts as 100 % and 180°."
  echo "LK settings: f = max-features, w = win-size, l = pyramid-levels, m = min-features (re-detection"
  echo "threshold); the element's default is ${default_label#lk }. Each with flowvelocity's default estimator; a"
  echo "label ending in \"mean\" is the thesis's plain mean. Dense: DIS presets and Farneback (OpenCV's"
  echo "sample parameters) on the whole frame, region velocity = mean flow over the region."
  echo
  for s in $sizes; do
    echo "![median error against run time, $s](motion_median_$s.png)"
    echo "![p95 error against run time, $s](motion_p95_$s.png)"
    echo
  done
  echo "### Pareto front"
  echo
  echo "$findings"
  echo
  echo "The errors are pooled over the scenes, and six of the nine are pan variants (whole frame, easy):"
  echo "the median mostly measures those; the p95 measures the region scenes (objects, rotate, zoom)."
  echo "The table per scene below tells them apart."
  echo
  if [[ -n $dense_median || -n $dense_p95 ]]; then
    echo -n "**Recommendation:** "
    [[ -n $dense_median ]] && echo -n "$dense_median on the median-error front; "
    [[ -n $dense_p95 ]] && echo -n "$dense_p95 on the p95 (tail error) front ($tail_compare); "
    echo "the dense flow averages the whole region, where the sparse mean over"
    echo "features is biased when they do not sample it evenly (rotation, zoom, an object's border)."
    echo "So \`featuretrack\` (or a sibling element) should offer \`method=lk|dis\`, its output the same"
    echo "tracks and motion metas, for the 3DOF region when the tail error matters more than the time."
    echo "Not added here: this report only measures."
    echo
  fi
  csv_md "$out/motion_configs.csv" "front_median=1" "size label rel_err_median% rel_err_p95% ang_err_median_deg ang_err_p95_deg ms_1thread_median ms_1thread_min ms_1thread_max ms_threads_median ms_threads_min ms_threads_max" \
    "size|setting|median rel. error %|p95 %|median angle °|p95 angle °|ms 1 thread|min|max|ms default threads|min|max"
  echo
  echo "### Per scene (median relative error %): the default, the front and the dense methods"
  echo
  awk -F, 'NR == 1 { next }
    ($7 == 1 || $8 == 1 || $2 ~ /^(dis|farneback)/) {
      key = $1 " | " $2; if (!(key in seen)) { seen[key] = 1; order[++n] = key }
      v[key, $3] = sprintf("%.2f", 100 * $4); if (!($3 in sc)) { sc[$3] = 1; scenes[++m] = $3 } }
    END { line = "| size | setting |"; sep = "|---|---|"
      for (j = 1; j <= m; j++) { line = line " " scenes[j] " |"; sep = sep "---|" }
      print line; print sep
      for (i = 1; i <= n; i++) { line = "| " order[i] " |"
        for (j = 1; j <= m; j++) line = line " " v[order[i], scenes[j]] " |"
        print line } }' "$out/motion_scenes.csv"
  echo
  echo "<details><summary>Every setting measured (motion_configs.csv)</summary>"
  echo
  csv_md "$out/motion_configs.csv" "" "size label rel_err_median% rel_err_p95% ang_err_median_deg ms_1thread_median ms_1thread_min ms_1thread_max ms_threads_median no_estimate front_median front_p95" \
    "size|setting|median %|p95 %|median angle °|ms 1 thread|min|max|ms threads|no estimate|front (median)|front (p95)"
  echo
  echo "</details>"
  echo
  echo "## 2. Pose (posit-pose methods)"
  echo
  echo "The synthetic cube (0.1 m at 0.45 m, f = 576 px), model points projected exactly plus Gaussian"
  echo "pixel noise σ; n points spread over the three faces. Rotation error: angle of R·R_trueᵀ;"
  echo "translation: % of the distance; angular velocity: % of |ω_true| (relative-rotation velocity,"
  echo "the element's default). µs per frame: estimate + velocity, one thread. The true rotation is"
  echo "about 0.5° a frame, so with pixel noise the frame-to-frame angular velocity is dominated by the"
  echo "pose noise of two frames (errors of 100 % and more): a downstream filter is needed to feel it."
  echo
  echo "![pose error against time](pose.png)"
  echo
  echo "σ = $sigma_plot px:"
  echo
  csv_md "$out/pose.csv" "sigma_px=$sigma_plot" "method refine points rot_err_median_deg rot_err_p95_deg trans_err_median_pct angvel_err_median_pct us_median us_min us_max fallbacks invalid" \
    "method|refine|points|rot. ° median|rot. ° p95|transl. % median|ang. vel. % median|µs/frame|min|max|fallbacks|invalid"
  echo
  echo "<details><summary>Every noise level and point count (pose.csv)</summary>"
  echo
  csv_md "$out/pose.csv" "" "method refine sigma_px points rot_err_median_deg rot_err_p95_deg trans_err_median_pct trans_err_p95_pct angvel_err_median_pct angvel_err_p95_pct us_median us_min us_max fallbacks invalid" \
    "method|refine|σ px|points|rot. ° median|p95|transl. % median|p95|ang. vel. % median|p95|µs|min|max|fallbacks|invalid"
  echo
  echo "</details>"
  echo
  echo "Real texture (pose_box.csv, src/pose/README.md): a box textured with photographs, webcam camera,"
  echo "blur and noise, model points of frame 0 tracked by LK through the outlier gate, re-acquisition and re-anchoring (anchor);"
  echo "error per third of the clip, ang. vel. as posit-pose gives it (the local fit) and as the two-pose difference, drift = fed point − true projection."
  echo
  csv_md "$out/pose_box.csv" "" "method anchor texture points segment valid rot_err_median_deg rot_err_p95_deg angvel_err_median_pct angvel_difference_err_median_pct rejected reacquired max_fed_residual_px fed_drift_median_px ms_median" \
    "method|anchor|texture|points|segment|valid|rot. ° median|p95|ang. vel. % median|difference % median|rejected|re-acquired|max fed residual px|drift px median|ms/frame"
  echo
  echo "## 3. The chain"
  echo
  echo "hapticgen files (pan for 2DOF and 3DOF, cube with its model file for 6DOF), decodebin, the"
  echo "elements, gaincontrol, spidarsink device=record, sync=false; wall time PLAYING to EOS. The ratio is"
  echo "frames/s of the pipeline over the decode-only pipeline on the same file, in the same repeat."
  echo
  csv_md "$out/chain.csv" "" "size pipeline frames fps_median fps_min fps_max decode_fps_median ratio_median ratio_min ratio_max" \
    "size|pipeline|frames|frames/s|min|max|decode only frames/s|ratio|min|max"
  echo
  echo "Servo (bench-spidar on the simulated SPIDAR-G, ${servo_s} s at 1 kHz, targets at 30 Hz as from a"
  echo "video): the latency is from set_target(), where spidarsink hands over a buffer's force at its"
  echo "render time, to the first servo exchange carrying it."
  echo
  csv_md "$out/servo.csv" "" "key value" "measure|value"
  echo
  echo "## 4. Gain laws (thesis Fig. 12)"
  echo
  echo "Buffers with a GstHapticMotionMeta of known image velocity pushed through a real gaincontrol"
  echo "(GstHarness); the force is its GstHapticForceMeta. Linear: one buffer at 600 px/s first, so"
  echo "Vmax(T) = 600 px/s."
  echo
  echo "![force against velocity](gain.png)"
  echo
  csv_md "$out/gain_points.csv" "" "law alpha_s_px force_at_200_px_s_n force_at_400_px_s_n fraction_of_fmax_at_200 fraction_of_fmax_at_400" \
    "law|α (s/px)|F at 200 px/s (N)|F at 400 px/s (N)|F/Fmax at 200|F/Fmax at 400"
  echo
  echo "## 5. Real footage"
  echo
  echo "Clips and photographs: Debian's \`opencv-doc\` (examples/data), $real_status. They are measured"
  echo "in the full report, and in the quick one only when already cached (the quick report never downloads)."
  echo
  if rows "$out/motion_texture.csv"; then
    echo "### 5.1 Error against known motion on real textures"
    echo
    echo "Photographs (baboon: fur; fruits: smooth, flat areas; building: repeated structure; quick: baboon"
    echo "only) as the plane of the pan, rotate and zoom scenes of section 1 (\`hapticgen --texture\`,"
    echo "src/synth/texture_warp.h: mirrored at the borders, band-limited, sampled by Catmull-Rom, the"
    echo "same exact truth), and a pan through a simulated sensor (read noise σ = 2, shot noise 0.3 per grey"
    echo "level, motion blur over half the frame interval). 640×480; the same error measure and timings as"
    echo "section 1 (ms from the generated scenes); \"front\" is the Pareto front on these scenes' median error."
    echo
    csv_md "$out/motion_texture.csv" "is_default=1" "label rel_err_median% rel_err_p95% ang_err_median_deg no_estimate ms_1thread_median front_median generated_rel_err_median% generated_front_median" \
      "default setting|median rel. error % (photos)|p95 %|median angle °|no estimate|ms 1 thread|on the photo front|median % generated|on the generated front"
    echo
    echo "The front on the photographs, and the dense methods:"
    echo
    awk -F, 'NR == 1 || $14 == 1 || $2 != "lk"' "$out/motion_texture.csv" > "$out/.tex_front.csv"
    csv_md "$out/.tex_front.csv" "" "label rel_err_median% rel_err_p95% ang_err_median_deg no_estimate ms_1thread_median front_median generated_rel_err_median% generated_front_median" \
      "setting|median rel. error % (photos)|p95 %|median angle °|no estimate|ms 1 thread|on the photo front|median % generated|on the generated front"
    rm -f "$out/.tex_front.csv"
    echo
    echo "Per photo scene (median relative error %), the default, f200 l3 m100 at both window sizes, and DIS:"
    echo
    awk -F, 'NR == 1 { next }
      ($8 == 1 || $2 ~ /^lk f200 w(11|21) l3 m100$/ || $2 ~ /^dis/) {
        key = $2; if (!(key in seen)) { seen[key] = 1; order[++n] = key }
        v[key, $3] = sprintf("%.2f", 100 * $4); if (!($3 in sc)) { sc[$3] = 1; scenes[++m] = $3 } }
      END { line = "| setting |"; sep = "|---|"
        for (j = 1; j <= m; j++) { line = line " " scenes[j] " |"; sep = sep "---|" }
        print line; print sep
        for (i = 1; i <= n; i++) { line = "| " order[i] " |"
          for (j = 1; j <= m; j++) line = line " " v[order[i], scenes[j]] " |"
          print line } }' "$out/motion_texture_scenes.csv"
    echo
  fi
  if rows "$out/real_clips.csv"; then
    echo "### 5.2 False force where nothing moves, and at cuts"
    echo
    echo "The 2DOF chain as a user runs it: \`filesrc ! decodebin ! videoconvert ! featuretrack ! flowvelocity"
    echo "! gaincontrol method=arctan fmax=2\`, |F| from each buffer's force meta. vtest.avi (768×576, 10 fps,"
    echo "static camera): two fixed regions nobody enters — \"region change\" is the largest share of the"
    echo "region's pixels changing by more than 20 grey levels between two frames (sensor noise and"
    echo "compression; a person crossing gives 10 % and more), so every newton there is false force."
    echo "Megamind.avi (720×528 trailer, whole frame): the cuts are found from the luma histogram (a jump"
    echo "of more than 0.15 in half the L1 distance of 64-bin histograms, and 3× the five before it)."
    echo "A **jolt** is a frame whose |F| exceeds 1.25× the largest of the five before it plus 0.1 N (the"
    echo "target: none at a cut or in a static region). min samples: the fewest features behind a frame"
    echo "that produced force. Every flowvelocity estimator the build offers, at win-size 21 and 11."
    echo
    csv_md "$out/real_clips.csv" "" "clip region variant region_change_max% force_max_n force_p95_n force_median_n jolts jolt_frames cut_force_max_n cut_around_max_n min_samples" \
      "clip|region|variant|region change %|max F (N)|p95 F (N)|median F (N)|jolts|jolt frames|max F at a cut (N)|max F in the 5 before (N)|min samples"
    echo
    for rp in "${real_plots[@]}"; do
      echo "![|F| per frame, ${rp#*|}](${rp%%|*})"
    done
    echo
    if [[ $(wc -l < "$out/real_cuts.csv") -gt 1 ]]; then
      echo "Per cut:"
      echo
      csv_md "$out/real_cuts.csv" "" "clip variant cut_frame hist_diff force_at_cut_n max_5_before_n max_5_after_n is_jolt" \
        "clip|variant|cut frame|histogram jump|F at the cut (N)|max F, 5 before (N)|max F, 5 after (N)|jolt"
      echo
    fi
  fi
  if [[ -z $clips_used ]]; then
    echo "Nothing measured here: $real_status."
    echo
  fi
  echo "## 6. featuretrack's default window"
  echo
  echo "The default is the LK setting marked \"featuretrack default\" in section 1 ($default_label). Both"
  echo "window sizes at f200 l3 m100, on every set this report measured:"
  echo
  awk -F, -v tex="$out/motion_texture.csv" '
    BEGIN { while ((getline l < tex) > 0) { split(l, f, ","); tm[f[3]] = f[8]; tp[f[3]] = f[9] } }
    NR == 1 { print "| setting | size | median % generated | p95 % generated | ms 1 thread | min | max | median % photos | p95 % photos |"
              print "|---|---|---|---|---|---|---|---|---|"; next }
    $3 ~ /^lk f200 w(11|21) l3 m100( mean)?$/ {
      pm = ($1 == "640x480" && ($3 in tm)) ? sprintf("%.2f", 100 * tm[$3]) : "-"
      pp = ($1 == "640x480" && ($3 in tp)) ? sprintf("%.2f", 100 * tp[$3]) : "-"
      printf "| %s | %s | %.2f | %.2f | %.3f | %.3f | %.3f | %s | %s |\n", $3, $1, 100 * $8, 100 * $9, $14, $15, $16, pm, pp }' \
    "$out/motion_configs.csv"
  echo
  if rows "$out/real_clips.csv"; then
    def_est=$(awk -F, 'NR > 1 && $7 == 1 {print $4; exit}' "$out/real_clips.csv")
    echo "On the real clips, flowvelocity's default estimator ($def_est):"
    echo
    csv_md "$out/real_clips.csv" "estimator=$def_est&method=$(awk -F, 'NR > 1 && $7 == 1 {print $5; exit}' "$out/real_clips.csv")" "clip region win_size force_max_n force_p95_n jolts" \
      "clip|region|win-size|max F (N)|p95 F (N)|jolts"
    echo
  fi
  echo "$default_note"
  echo
  echo "Why 11 (measured 2026-12-16, full report, and the issue's own quick grid before it): two to three"
  echo "times less time per frame in every run; as accurate or better on the photographs (median and"
  echo "p95) and on the objects scene; the same false force on the real clips. w21 keeps the pooled"
  echo "generated median by a few hundredths of a percent (the pan variants, far below what is felt)."
  echo "When the tables above say otherwise on a new run, the default should be measured again."
  echo
  echo "CSV beside this file: motion_configs.csv, motion_scenes.csv, motion_summary.csv, pose.csv,"
  echo "chain.csv, servo.csv (spidar.txt raw), gain_curves.csv, gain_points.csv; with real footage"
  echo "motion_texture.csv, motion_texture_scenes.csv, real_clips.csv, real_cuts.csv, real_forces.csv,"
  echo "real_scan.csv (per frame: the histogram jump and each region's change)."
} > "$out/REPORT.md"
echo "==> $out/REPORT.md ($mode run, $total_s s)"
