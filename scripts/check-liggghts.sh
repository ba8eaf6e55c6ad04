#!/usr/bin/env bash
# Real-tool comparison: grains against LIGGGHTS 3.8 (Debian package `liggghts`) on two-body oblique
# impacts (scripts/liggghts/sphere_sphere.*, sphere_wall.*). For each case it runs the LIGGGHTS deck
# and the grains scene, then scripts/liggghts/compare.py on positions, velocities and angular
# velocities (relative tolerance GRAINS_LIGGGHTS_TOL, default 1e-6). It also runs
# scripts/liggghts/reference.py, an independent Python implementation of the LIGGGHTS law, on the
# grains scene and checks it against LIGGGHTS to 1e-8: that proves the deck and the scene describe
# the same case, so a grains failure is grains' own.
# Usage: scripts/check-liggghts.sh [GRAINS_BINARY]   (default target/release/grains)
# Without LIGGGHTS installed it prints a loud SKIP and exits 0, unless GRAINS_REQUIRE_LIGGGHTS=1.
# LIGGGHTS=/path/to/binary picks the LIGGGHTS executable; GRAINS_LIGGGHTS_KEEP=1 keeps the run folders.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
DIR="$ROOT/scripts/liggghts"
TOL="${GRAINS_LIGGGHTS_TOL:-1e-6}"
REF_TOL=1e-8
CASES=(sphere_sphere sphere_wall)

GRAINS_ARG="${1:-target/release/grains}"
if [ ! -x "$GRAINS_ARG" ]; then
  echo "check-liggghts: ERROR: grains binary '$GRAINS_ARG' not found or not executable" >&2
  echo "usage: scripts/check-liggghts.sh GRAINS_BINARY" >&2
  exit 2
fi
GRAINS=$(realpath "$GRAINS_ARG")

LMP="${LIGGGHTS:-}"
if [ -z "$LMP" ]; then
  for cand in liggghts lmp_serial lmp; do
    if command -v "$cand" >/dev/null 2>&1; then LMP=$(command -v "$cand"); break; fi
  done
fi
if [ -z "$LMP" ] || [ ! -x "$LMP" ]; then
  if [ "${GRAINS_REQUIRE_LIGGGHTS:-0}" = 1 ]; then word="FAILED (GRAINS_REQUIRE_LIGGGHTS=1)"; else word=SKIPPED; fi
  echo "################################################################################" >&2
  echo "## check-liggghts: $word: no LIGGGHTS binary (liggghts, lmp_serial, lmp) found" >&2
  echo "## install it with: apt-get install -y liggghts   (Debian/Ubuntu, LIGGGHTS 3.8)" >&2
  echo "## or set LIGGGHTS=/path/to/binary; GRAINS_REQUIRE_LIGGGHTS=1 makes this a failure" >&2
  echo "################################################################################" >&2
  if [ "${GRAINS_REQUIRE_LIGGGHTS:-0}" = 1 ]; then exit 1; fi
  exit 0
fi
echo "LIGGGHTS: $LMP"
echo "grains:   $GRAINS"

WORK=$(mktemp -d "${TMPDIR:-/tmp}/check-liggghts.XXXXXX")
cleanup() {
  if [ "${GRAINS_LIGGGHTS_KEEP:-0}" = 1 ]; then echo "run folders kept in $WORK"; else rm -rf "$WORK"; fi
}
trap cleanup EXIT

fail=0
summary=()
for c in "${CASES[@]}"; do
  echo "--- $c ---"
  run="$WORK/$c"
  mkdir -p "$run/liggghts"
  status=PASS

  # LIGGGHTS (the deck writes $c.dump into the current folder)
  if ! (cd "$run/liggghts" && "$LMP" -in "$DIR/$c.in" -log none -echo none >screen.txt 2>&1) \
      || [ ! -s "$run/liggghts/$c.dump" ]; then
    echo "LIGGGHTS failed on $c.in; last lines of its output:"
    tail -n 20 "$run/liggghts/screen.txt" || true
    summary+=("FAIL $c: LIGGGHTS run failed")
    fail=1
    continue
  fi
  dump="$run/liggghts/$c.dump"

  # independent reference of the LIGGGHTS law, run on the grains scene
  if python3 "$DIR/reference.py" "$DIR/$c.toml" --out "$run/reference" >"$run/reference.log" 2>&1 \
      && python3 "$DIR/compare.py" "$dump" "$run/reference/motion_data.txt" --tol "$REF_TOL" \
           --name "$c (reference.py vs LIGGGHTS)"; then
    :
  else
    echo "the deck $c.in and the scene $c.toml no longer describe the same case (or LIGGGHTS changed)"
    cat "$run/reference.log" || true
    status=FAIL
  fi

  # grains
  if "$GRAINS" run "$DIR/$c.toml" --out "$run/grains" >"$run/grains.log" 2>&1; then
    motion="$run/grains/motion_data.txt"
    if [ ! -f "$motion" ]; then
      found=$(find "$run/grains" -name motion_data.txt | head -n 1)
      motion="${found:-$motion}"
    fi
    if [ -f "$motion" ]; then
      if ! python3 "$DIR/compare.py" "$dump" "$motion" --tol "$TOL" --name "$c (grains vs LIGGGHTS)"; then
        status=FAIL
      fi
    else
      echo "grains wrote no motion_data.txt under $run/grains"
      status=FAIL
    fi
  else
    echo "grains failed on $c.toml; last lines of its output:"
    tail -n 20 "$run/grains.log" || true
    status=FAIL
  fi
  summary+=("$status $c")
  if [ "$status" != PASS ]; then fail=1; fi
done

echo "=== check-liggghts summary (tolerance $TOL) ==="
for s in "${summary[@]}"; do echo "$s"; done
if [ "$fail" != 0 ]; then
  echo "check-liggghts: FAILED"
  exit 1
fi
echo "check-liggghts: all cases passed"
