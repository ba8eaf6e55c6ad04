#!/usr/bin/env bash
# Print the grains scene of the throughput case for a data file of examples/gen_bench_data.py:
# examples/bench.toml's contact law (the three LIGGGHTS switches, velocity Verlet, formula
# damping), six planes at the data file's box, STEPS steps, stats.csv every 500 steps (LIGGGHTS's
# thermo interval), one binary frame at the start and at the end, no text frames, no checkpoints.
# Usage: bench/write_scene.sh DATA STEPS > scene.toml   (DATA is named by its file name: keep the
# scene next to it)
set -euo pipefail
DATA="${1:?usage: bench/write_scene.sh DATA STEPS}"
STEPS="${2:?usage: bench/write_scene.sh DATA STEPS}"
read -r XHI YHI ZHI < <(awk '/xlo xhi/{x=$2} /ylo yhi/{y=$2} /zlo zhi/{z=$2} END{print x, y, z}' "$DATA")
cat <<EOT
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
file = "$(basename "$DATA")"
materials = ["glass", "glass"]

[output]
output_frequency = $STEPS
stats_every = 500
motion = false
vtk = false
checkpoint_minutes = 0
EOT
