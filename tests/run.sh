#!/usr/bin/env bash
# Runs every test: installs what is missing, builds, meson test, and closes
# with one line "N passed, N failed". Idempotent.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
"$root/pipelines/setup.sh" --tests
echo "==> meson test (all suites)"
status=0
meson test -C build --print-errorlogs --num-processes 2 "$@" || status=$?
python3 - "$root/build/meson-logs/testlog.json" <<'PY'
import json, sys
passed = failed = skipped = 0
for line in open(sys.argv[1]):
    r = json.loads(line)["result"]
    if r in ("OK", "EXPECTEDFAIL"): passed += 1
    elif r == "SKIP": skipped += 1
    else: failed += 1
print(f"tests: {passed} passed, {failed} failed, {skipped} skipped")
PY
exit $status
