#!/usr/bin/env bash
# Runs every test: installs what is missing, builds, meson test, and closes
# with one line "N passed, N failed". Idempotent.
#   tests/run.sh              all suites in ./build
#   tests/run.sh --sanitize   the same suites built with ASan + UBSan in
#                             ./build-asan (the fuzz and report suites, which
#                             build their own way, are left out)
# Further arguments go to meson test (e.g. --suite gst).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
"$root/pipelines/setup.sh" --tests
builddir=build
extra=()
if [[ ${1:-} == --sanitize ]]; then
  shift
  builddir=build-asan
  if [[ ! -f $builddir/build.ninja ]]; then
    echo "==> configuring $builddir/ (ASan + UBSan)"
    meson setup "$builddir" -Db_sanitize=address,undefined -Db_lundef=false -Dbuildtype=debug
  fi
  echo "==> building (ninja -C $builddir)"
  ninja -C "$builddir"
  # Plugins are loaded in the test process (the registry scanner is not
  # instrumented); gst-launch-1.0 loads the instrumented plugin too.
  export GST_REGISTRY_FORK=no
  # The one leak GLib makes by design at start-up is suppressed by name in
  # tests/lsan.supp, which needs allocation stacks through GLib: it is built
  # without frame pointers, so the fast unwinder stops at g_malloc. Ten
  # frames reach the suppression and our code; the slow unwinder's cost
  # grows with the depth (the default is thirty). G_SLICE=always-malloc:
  # GstBuffer, GstEvent, GstCaps and the like come from GSlice, whose slabs
  # would hide their leaks.
  export ASAN_OPTIONS=detect_leaks=1:verify_asan_link_order=0:abort_on_error=1:fast_unwind_on_malloc=0:malloc_context_size=10
  export LSAN_OPTIONS=suppressions=$root/tests/lsan.supp
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export G_SLICE=always-malloc
  # An instrumented build runs two to three times slower.
  extra=(--no-suite fuzz --no-suite report --timeout-multiplier 3)
fi
echo "==> meson test in $builddir/"
status=0
meson test -C "$builddir" --print-errorlogs --num-processes 2 "${extra[@]}" "$@" || status=$?
# The last line is "N passed, N failed"; skipped tests, if any, on the line
# before it.
python3 - "$root/$builddir/meson-logs/testlog.json" <<'PY'
import json, sys
passed = failed = skipped = 0
for line in open(sys.argv[1], errors="replace"):
    if not line.strip(): continue
    try:
        r = json.loads(line)["result"]
    except (ValueError, KeyError):  # a line cut short (a run stopped mid-write)
        print("unreadable test log line: " + line[:80].rstrip(), file=sys.stderr)
        r = "ERROR"
    if r in ("OK", "EXPECTEDFAIL"): passed += 1
    elif r == "SKIP": skipped += 1
    else: failed += 1
if skipped:
    print(f"{skipped} skipped")
print(f"{passed} passed, {failed} failed")
PY
exit $status
