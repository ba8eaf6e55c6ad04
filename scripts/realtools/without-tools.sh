#!/usr/bin/env bash
# The real-tool checks must fail, not skip, when a tool is missing (issue 9): run
# scripts/check-real-tools.sh with a PATH that holds every program of /usr/bin and /bin except
# ParaView's, Blender and ffmpeg's, and expect a non-zero exit and a "not installed" failure from
# each check.
#
#   scripts/realtools/without-tools.sh [BIN]     BIN: the grains binary (default target/release/grains)
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=$(realpath "${1:-$ROOT/target/release/grains}")
T=$(mktemp -d "${TMPDIR:-/tmp}/grains-without-tools.XXXXXX")
trap 'rm -rf "$T"' EXIT
mkdir "$T/bin"
for d in /usr/local/bin /usr/bin /bin; do
    for p in "$d"/*; do
        n=$(basename "$p")
        case "$n" in paraview* | pvbatch* | pvpython* | blender* | ffmpeg* | ffprobe* | xvfb-run) continue ;; esac
        [ -e "$T/bin/$n" ] || ln -s "$p" "$T/bin/$n"
    done
done
PATH="$T/bin" bash "$ROOT/scripts/check-real-tools.sh" "$BIN" >"$T/out" 2>&1
rc=$?
fail=0
[ $rc -ne 0 ] || { echo "FAIL: check-real-tools.sh passed without ParaView, Blender and ffmpeg"; fail=1; }
for check in paraview blender video examples; do
    if sed -n "/^--- realtools\/$check.sh ---/,/^--- $check: /p" "$T/out" | grep -q "not installed"; then
        echo "ok   $check.sh fails: $(sed -n "/^--- realtools\/$check.sh ---/,/^--- $check: /p" "$T/out" | grep -m1 "not installed")"
    else
        echo "FAIL: $check.sh did not say a tool is not installed:"; sed -n "/^--- realtools\/$check.sh ---/,/^--- $check: /p" "$T/out"; fail=1
    fi
done
[ $fail = 0 ] && echo "PASS: without the tools, check-real-tools.sh fails (exit $rc) and names what is missing"
exit $fail
