#!/usr/bin/env bash
# A million particles on this machine: grains on the throughput case at N = 1,000,000.
#
# Usage: bench/million.sh [STEPS] [THREADS] [N]     (defaults 300, all cores, 1000000)
#
# Writes the 100 × 100 × 100 lattice (examples/gen_bench_data.py; another N as in
# bench/vs_liggghts.sh), the scene with examples/bench.toml's contact law in the data file's box, and
# runs `grains run --profile` for STEPS steps as a whole process under /usr/bin/time -v. Prints the
# steps/s and particle-steps/s of the whole process and of the step loop (run.log's wall time), the
# peak resident memory and that per particle, and the profile. The first few hundred steps are mostly
# free fall (few contacts): their speed is not that of a dense packing (see bench/vs_liggghts.sh).
# Environment: GRAINS (default target/release/grains), GRAINS_BENCH_KEEP=1 keeps the work folder.
set -euo pipefail
cd "$(dirname "$0")/.."
STEPS="${1:-300}"
THREADS="${2:-$(nproc)}"
N="${3:-1000000}"
GRAINS=$(realpath "${GRAINS:-target/release/grains}")
if [ ! -x "$GRAINS" ]; then
  echo "million: no grains binary at $GRAINS: run cargo build --release -p grains" >&2
  exit 2
fi
WORK=$(mktemp -d "${TMPDIR:-/tmp}/million.XXXXXX")
cleanup() {
  if [ "${GRAINS_BENCH_KEEP:-0}" = 1 ]; then echo "work folder kept: $WORK"; else rm -rf "$WORK"; fi
}
trap cleanup EXIT

DIMS=$(bench/lattice_dims.sh "$N")
# shellcheck disable=SC2086
python3 examples/gen_bench_data.py $DIMS "$WORK/lattice.data" >/dev/null
bench/write_scene.sh "$WORK/lattice.data" "$STEPS" >"$WORK/bench.toml"
echo "N=$N ($DIMS) threads=$THREADS steps=$STEPS"

t0=$(date +%s.%N)
if ! (cd "$WORK" && /usr/bin/time -v -o run.time "$GRAINS" run bench.toml --out run --threads "$THREADS" --profile \
    >run.out 2>&1); then
  echo "grains failed:"; tail -n 20 "$WORK/run.out"; exit 1
fi
t1=$(date +%s.%N)

python3 - "$WORK" "$N" "$STEPS" "$t0" "$t1" <<'EOF'
import sys
work, n, steps, t0, t1 = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
rss = next(int(l.split(":")[1]) for l in open(f"{work}/run.time") if "Maximum resident set size" in l)
log = open(f"{work}/run/run.log").read()
loop = float(next(l.split()[2] for l in log.splitlines() if l.startswith("wall time:")))
whole = t1 - t0
print(f"whole process: {whole:.2f} s, {steps / whole:.2f} steps/s, {n * steps / whole / 1e6:.3f} M particle-steps/s")
print(f"run (setup and steps, run.log): {loop:.2f} s, {steps / loop:.2f} steps/s, {n * steps / loop / 1e6:.3f} M particle-steps/s")
print(f"peak memory: {rss / 1024:.1f} MiB, {rss * 1024 / n:.0f} bytes per particle")
print(log[log.index("profile (wall time per stage):"):], end="")
EOF
