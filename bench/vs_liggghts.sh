#!/usr/bin/env bash
# grains against LIGGGHTS 3.8 on the throughput case, whole processes side by side.
#
# Usage: bench/vs_liggghts.sh [N] [THREADS] [STEPS]        (defaults 100000 1 5000)
#
# N spheres on a simple-cubic lattice (examples/gen_bench_data.py; N = 10000 is 25 × 25 × 16,
# 100000 is 50 × 50 × 40, 1000000 is 100 × 100 × 100, another N must be nx·nx·nz) settle for STEPS
# steps in a closed box of six planes, the data file's box. grains runs a scene written here with
# examples/bench.toml's contact law (the three LIGGGHTS switches, velocity Verlet, formula
# damping) and `--threads THREADS`; LIGGGHTS runs bench/liggghts/bench.in under
# `mpirun -np THREADS`. The two alternate for ROUNDS rounds (env GRAINS_BENCH_ROUNDS, default 3,
# at least 3), each timed as a whole process (start, reading the data file, the steps, output,
# exit) with /usr/bin/time -v for the peak resident memory (summed over LIGGGHTS's processes).
#
# Output per code: best and median wall time, particle-steps/s (N · STEPS / wall time) at both,
# peak memory. Then the check that both did the same work: after STEPS steps, the translational
# kinetic energy and the mean coordination number (particle-particle contacts × 2 / N; grains:
# stats.csv's last row, LIGGGHTS: contact/atom summed) must agree within 5 % (GRAINS_BENCH_TOL),
# else the script fails (exit 1, after a FAILED line and the ratio). It also prints the kinetic
# energies' difference every 500 steps. (The settled packing's residual kinetic energy is chaotic:
# scaling grains's initial velocities by 1 + 1e-5 moves it by 11 % at N = 10000 after 5000 steps,
# see the README's Performance section; the coordination number is robust.) The last line:
#   ratio grains/liggghts particle-steps/s N=<N> threads=<T>: <best grains / best LIGGGHTS>
#
# Environment: GRAINS (binary, default target/release/grains: build it with
# `cargo build --release -p grains`), LIGGGHTS (default: liggghts on PATH; `apt-get install -y
# liggghts`), GRAINS_BENCH_KEEP=1 keeps the work folder. grains writes stats.csv every 500 steps
# (LIGGGHTS's thermo interval) and one binary frame at the start and at the end; no text frames.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
N="${1:-100000}"
T="${2:-1}"
STEPS="${3:-5000}"
ROUNDS="${GRAINS_BENCH_ROUNDS:-3}"
TOL="${GRAINS_BENCH_TOL:-0.05}"
if [ "$ROUNDS" -lt 3 ]; then ROUNDS=3; fi

GRAINS=$(realpath "${GRAINS:-target/release/grains}")
if [ ! -x "$GRAINS" ]; then
  echo "vs_liggghts: no grains binary at $GRAINS: run cargo build --release -p grains" >&2
  exit 2
fi
LMP="${LIGGGHTS:-$(command -v liggghts || true)}"
if [ -z "$LMP" ] || [ ! -x "$LMP" ]; then
  echo "vs_liggghts: no LIGGGHTS binary (apt-get install -y liggghts, or set LIGGGHTS=...)" >&2
  exit 2
fi
MPIRUN=(mpirun -np "$T")
if [ "$(id -u)" = 0 ]; then MPIRUN=(mpirun --allow-run-as-root -np "$T"); fi

case "$N" in
  10000) DIMS="25 25 16" ;;
  100000) DIMS="50 50 40" ;;
  1000000) DIMS="100 100 100" ;;
  *) DIMS=$(python3 -c "
import sys
n = $N
best = None
for nx in range(1, int(round(n ** 0.5)) + 1):
    if n % (nx * nx) == 0:
        nz = n // (nx * nx)
        if best is None or abs(nx - nz) < abs(best[0] - best[1]):
            best = (nx, nz)
print(best[0], best[0], best[1])
") ;;
esac

WORK=$(mktemp -d "${TMPDIR:-/tmp}/vs-liggghts.XXXXXX")
cleanup() {
  if [ "${GRAINS_BENCH_KEEP:-0}" = 1 ]; then echo "work folder kept: $WORK"; else rm -rf "$WORK"; fi
}
trap cleanup EXIT

# shellcheck disable=SC2086
python3 examples/gen_bench_data.py $DIMS "$WORK/lattice.data" >/dev/null
read -r XHI YHI ZHI < <(awk '/xlo xhi/{x=$2} /ylo yhi/{y=$2} /zlo zhi/{z=$2} END{print x, y, z}' "$WORK/lattice.data")

# The scene: examples/bench.toml's law and box, fitted to this data file.
cat >"$WORK/bench.toml" <<EOF
[simulation]
time_step = 1e-5
steps = $STEPS
gravity = [0.0, 0.0, -9.81]
integrator = "velocity_verlet"
normal_damping = "formula"
normal_tension = true
tangential_damping = false
rolling_normal_force = "elastic"
rolling_cdt = "liggghts"

[[material]]
name = "glass"
density = 2500.0
normal_stiffness = 200.0
tangential_stiffness = 200.0
restitution = 0.5
sliding_friction = 0.5
rolling_friction = 0.1

[[wall]]
name = "x0"
point = [0.0, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
[[wall]]
name = "x1"
point = [$XHI, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]
[[wall]]
name = "y0"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
[[wall]]
name = "y1"
point = [0.0, $YHI, 0.0]
normal = [0.0, -1.0, 0.0]
[[wall]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[wall]]
name = "lid"
point = [0.0, 0.0, $ZHI]
normal = [0.0, 0.0, -1.0]

[[read]]
file = "lattice.data"
materials = ["glass", "glass"]

[output]
output_frequency = $STEPS
stats_every = 500
motion = false
vtk = false
checkpoint_minutes = 0
EOF

echo "N=$N ($DIMS) threads=$T steps=$STEPS rounds=$ROUNDS; box 0..$XHI × 0..$YHI × 0..$ZHI m"
echo "grains:   $GRAINS --threads $T"
echo "LIGGGHTS: ${MPIRUN[*]} $LMP -in bench/liggghts/bench.in"

now() { date +%s.%N; }
for r in $(seq 1 "$ROUNDS"); do
  t0=$(now)
  if ! (cd "$WORK" && /usr/bin/time -v -o "g$r.time" "$GRAINS" run bench.toml --out "g$r" --threads "$T" \
      >"g$r.out" 2>&1); then
    echo "grains failed in round $r:"; tail -n 20 "$WORK/g$r.out"; exit 1
  fi
  t1=$(now)
  echo "$t0 $t1" >"$WORK/g$r.wall"
  # Only the last round's folder is read; the others go, to keep the disk free.
  if [ "$r" -lt "$ROUNDS" ]; then rm -rf "$WORK/g$r"; fi

  t0=$(now)
  if ! (cd "$WORK" && "${MPIRUN[@]}" sh -c '/usr/bin/time -v -o "l'"$r"'.time.${OMPI_COMM_WORLD_RANK:-0}" "$0" "$@"' \
      "$LMP" -in "$ROOT/bench/liggghts/bench.in" -var DATA lattice.data -var STEPS "$STEPS" \
      -log "l$r.log" -echo none >"l$r.out" 2>&1); then
    echo "LIGGGHTS failed in round $r:"; tail -n 20 "$WORK/l$r.out"; exit 1
  fi
  t1=$(now)
  echo "$t0 $t1" >"$WORK/l$r.wall"
  echo "round $r: grains $(awk '{printf "%.2f", $2 - $1}' "$WORK/g$r.wall") s, LIGGGHTS $(awk '{printf "%.2f", $2 - $1}' "$WORK/l$r.wall") s"
done

python3 - "$WORK" "$N" "$T" "$STEPS" "$ROUNDS" "$TOL" <<'EOF'
import glob, statistics, sys

work, n, t, steps, rounds, tol = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6])

def wall(name):
    a, b = open(f"{work}/{name}.wall").read().split()
    return float(b) - float(a)

def rss_kib(pattern):
    total = 0
    for path in glob.glob(f"{work}/{pattern}"):
        for line in open(path):
            if "Maximum resident set size" in line:
                total += int(line.split(":")[1])
    return total

codes = {}
for code, key in (("grains", "g"), ("LIGGGHTS", "l")):
    times = [wall(f"{key}{r}") for r in range(1, rounds + 1)]
    mem = max(rss_kib(f"{key}{r}.time" + (".*" if key == "l" else "")) for r in range(1, rounds + 1))
    codes[code] = (min(times), statistics.median(times), mem)
    best, med, mem = codes[code]
    print(f"{code:9s} best {best:8.2f} s ({n * steps / best / 1e6:6.3f} M particle-steps/s)  "
          f"median {med:8.2f} s ({n * steps / med / 1e6:6.3f} M particle-steps/s)  "
          f"peak memory {mem / 1024:7.1f} MiB ({mem * 1024 / n:6.0f} B/particle)")

# grains: stats.csv's last row
rows = [l.strip().split(",") for l in open(f"{work}/g{rounds}/stats.csv") if l.strip()]
head, last = rows[0], rows[-1]
col = {h: i for i, h in enumerate(head)}
g_step = int(last[col["step"]])
g_n = int(last[col["n_particles"]])
g_ke = float(last[col["kinetic_translational"]])
g_z = 2.0 * float(last[col["contacts"]]) / g_n

# LIGGGHTS: the line after the last thermo header with zsum
lines = open(f"{work}/l{rounds}.log").read().splitlines()
l_step = l_n = l_ke = l_z = None
for i, line in enumerate(lines):
    w = line.split()
    if w[:3] == ["Step", "Atoms", "KinEng"] and "v_Z" in w or (w[:3] == ["Step", "Atoms", "KinEng"] and "Z" in w):
        v = lines[i + 1].split()
        l_step, l_n, l_ke, l_z = int(v[0]), int(v[1]), float(v[2]), float(v[4])
if l_step is None:
    sys.exit("vs_liggghts: no contact statistics in LIGGGHTS's log")

# The kinetic energy along the run: LIGGGHTS's thermo rows (every 500 steps) against stats.csv's.
l_ke_at = {}
for i, line in enumerate(lines):
    if line.split()[:3] == ["Step", "Atoms", "KinEng"] and len(line.split()) == 3:
        for row in lines[i + 1:]:
            v = row.split()
            if len(v) != 3 or not v[0].isdigit():
                break
            l_ke_at[int(v[0])] = float(v[2])
g_ke_at = {int(r[col["step"]]): float(r[col["kinetic_translational"]]) for r in rows[1:]}
common = sorted(set(l_ke_at) & set(g_ke_at))
if common:
    print("kinetic energy along the run, by step:")
    print("  " + "  ".join(f"{k:>6d}" for k in common))
    print("  " + "  ".join(f"{100 * (g_ke_at[k] - l_ke_at[k]) / l_ke_at[k]:+5.2f}%" for k in common)
          + "   (grains - LIGGGHTS) / LIGGGHTS")

ok = g_step == steps and l_step == steps and g_n == n and l_n == n
print(f"after {steps} steps:       grains          LIGGGHTS        relative difference")
for what, a, b in (("kinetic energy (J)", g_ke, l_ke), ("coordination number", g_z, l_z)):
    d = abs(a - b) / abs(b) if b != 0 else float("inf")
    ok &= d <= tol
    print(f"  {what:20s} {a:<15.6g} {b:<15.6g} {100 * d:.2f} %{'' if d <= tol else f'  > {100 * tol:g} %: NOT THE SAME WORK'}")
if not ok:
    print(f"vs_liggghts: FAILED: the two codes did not do the same work (steps {g_step}/{l_step}, particles {g_n}/{l_n})")
ratio = codes["LIGGGHTS"][0] / codes["grains"][0]
print(f"ratio grains/liggghts particle-steps/s N={n} threads={t}: {ratio:.3f}")
sys.exit(0 if ok else 1)
EOF
