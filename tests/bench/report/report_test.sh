#!/usr/bin/env bash
# meson test 'report-quick': the quick report end to end, so CI keeps it
# working. Checks REPORT.md, every PNG it links and that its tables have rows.
#   report_test.sh BUILD_ROOT OUT_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$1 out=$2
rm -rf "$out"
"$here/report.sh" --quick --no-build --build-dir "$build" --out "$out"
md="$out/REPORT.md"
[[ -s $md ]] || { echo "FAIL: no $md"; exit 1; }
fail=0
pngs=$(grep -o '([a-z0-9_x]*\.png)' "$md" | tr -d '()' | sort -u)
[[ -n $pngs ]] || { echo "FAIL: REPORT.md links no plot"; fail=1; }
for p in $pngs; do
  if [[ ! -s $out/$p ]] || [[ $(head -c 4 "$out/$p" | od -An -c | tr -d ' ') != "211PNG" ]]; then
    echo "FAIL: $p missing or not a PNG"; fail=1
  fi
done
# Every table: a header, the |---| line, and at least one row.
awk '/^\|---/ { sep = NR; next }
     sep && NR == sep + 1 { if ($0 !~ /^\|/) { print "FAIL: empty table at line " sep; bad = 1 } ; sep = 0 }
     END { exit bad }' "$md" || fail=1
tables=$(grep -c '^|---' "$md")
((tables >= 8)) || { echo "FAIL: only $tables tables"; fail=1; }
for csv in motion_configs motion_scenes motion_summary pose chain servo gain_curves gain_points; do
  (($(wc -l < "$out/$csv.csv") >= 2)) || { echo "FAIL: $csv.csv has no rows"; fail=1; }
done
grep -q 'Pareto front' "$md" || { echo "FAIL: no Pareto section"; fail=1; }
grep -q '^## 5. Real footage' "$md" || { echo "FAIL: no real-footage section"; fail=1; }
grep -q '^## 6. featuretrack' "$md" || { echo "FAIL: no defaults section"; fail=1; }
# The real-footage section ran (clips cached or given) or says why not.
if [[ -f $out/real_clips.csv ]] && (($(wc -l < "$out/real_clips.csv") > 1)); then
  for csv in real_clips real_forces real_scan motion_texture motion_texture_scenes; do
    (($(wc -l < "$out/$csv.csv") >= 2)) || { echo "FAIL: $csv.csv has no rows"; fail=1; }
  done
else
  grep -q 'Nothing measured here: \|skipped' "$md" || { echo "FAIL: real footage neither measured nor skipped with a reason"; fail=1; }
fi
((fail == 0)) && echo "report: $tables tables, plots: $(echo $pngs | wc -w), all present"
exit $fail
