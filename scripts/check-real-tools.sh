#!/usr/bin/env bash
# Real-tool checks: open grains' output in the programs users use (ParaView 5.11, Blender 3.4, ffprobe)
# and check what they see. Slow (tens of seconds each), so not part of `cargo test`; CI runs it.
# Usage: scripts/check-real-tools.sh [path/to/grains]   (default target/release/grains)
set -uo pipefail
cd "$(dirname "$0")/.."
BIN=$(realpath "${1:-target/release/grains}")
# What each program sees is read by the probes in scripts/realtools/probes/ (pv_probe.py under
# pvbatch, blender_probe.py inside Blender, video_probe.sh around ffprobe): nothing outside the repository.
fail=0
for check in paraview blender video examples; do
  echo "--- realtools/$check.sh ---"
  if bash "scripts/realtools/$check.sh" "$BIN"; then
    echo "--- $check: PASS ---"
  else
    echo "--- $check: FAIL ---"
    fail=1
  fi
done
exit $fail
