#!/usr/bin/env bash
# Real-tool checks: open grains' output in the programs users use (ParaView 5.11, Blender 3.4, ffprobe)
# and check what they see. Slow (tens of seconds each), so not part of `cargo test`; CI runs it.
# Usage: scripts/check-real-tools.sh [path/to/grains]   (default target/release/grains)
set -uo pipefail
cd "$(dirname "$0")/.."
BIN=$(realpath "${1:-target/release/grains}")
# The client scripts (pv_check.py, blender_check.py, video_check.sh) live in the workplace's shared
# folder beside the repository: $GRAINS_SHARED, else ../shared, else /work/shared.
for cand in "${GRAINS_SHARED:-}" "$(pwd)/../shared" /work/shared; do
  if [ -n "$cand" ] && [ -d "$cand/clients" ]; then SHARED=$(realpath "$cand"); break; fi
done
if [ -z "${SHARED:-}" ]; then
  # Without the workplace's client scripts the checks cannot run: say so loudly, but do not turn CI
  # red for a missing input that is not the project's (set GRAINS_REQUIRE_CLIENTS=1 to fail instead).
  echo "check-real-tools: SKIPPED: no shared/clients folder found beside the repository or at /work/shared" >&2
  echo "check-real-tools: set GRAINS_SHARED to the folder that holds clients/ to run the checks" >&2
  [ "${GRAINS_REQUIRE_CLIENTS:-0}" = 1 ] && exit 2
  exit 0
fi
export GRAINS_CLIENTS="$SHARED/clients" PV_CHECK="$SHARED/clients/pv_check.py" VIDEO_CHECK="$SHARED/clients/video_check.sh"
echo "client scripts: $GRAINS_CLIENTS"
fail=0
for check in paraview blender video; do
  echo "--- realtools/$check.sh ---"
  if bash "scripts/realtools/$check.sh" "$BIN"; then
    echo "--- $check: PASS ---"
  else
    echo "--- $check: FAIL ---"
    fail=1
  fi
done
exit $fail
