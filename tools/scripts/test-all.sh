#!/usr/bin/env bash
# The tests of the README's second command, once `build/` is built: the Release suite and the
# smoke steps on it, then the sanitizer half (tools/scripts/sanitize-and-fuzz.sh: the suite
# under ASan + UBSan, a minute of fuzzing). The sanitizer build starts at once, at the lowest
# priority, beside the Release tests: on 2 cores they leave CPU idle part of the time (ffmpeg,
# chromium, waits on children), which the build takes without slowing them; then it has the
# machine. Its output goes to build/sanitizer-build.log, shown if it fails. Any failure of
# either half fails the script (and stops the other).
set -euo pipefail
cd "$(dirname "$0")/../.."
log=build/sanitizer-build.log
# Its own process group (setsid), so that a failure here stops the whole build.
setsid nice -n 19 bash tools/scripts/sanitize-and-fuzz.sh --build >"$log" 2>&1 &
builder=$!
trap 'kill -- -"$builder" 2>/dev/null || true' EXIT
ctest --test-dir build --output-on-failure -j2
bash tests/smoke/run.sh build
if ! wait "$builder"; then
  cat "$log" >&2
  echo "test-all: the sanitizer build failed (its log above: $log)" >&2
  exit 1
fi
trap - EXIT
bash tools/scripts/sanitize-and-fuzz.sh --test
