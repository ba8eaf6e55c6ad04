#!/usr/bin/env bash
# MPI check: `mpirun -np P grains run SCENE` against the same scene in one process, for P = 2 and 4
# (4 oversubscribes a 2-core machine). Scenes: the lattice box scripts/mpi/box.toml (1000 spheres,
# five plane walls; particles cross the subdomain cuts) and the tutorial (examples/tutorial.toml).
# Expectation: every file of the run folder but run.log is byte for byte that of one process
# (stats.csv, walls.csv, motion_data.txt, the frames and their .pvd): the decomposed run gives the
# same bits. So do the box with a pour of 200 more and the box writing its contact network (3
# processes), the box with --profile on 2 (process 0 prints a table of every process's stages), and
# the box with --render on 2 (process 0 plots and renders once MPI has ended: one process's plots
# and frames).
# Checkpoints: a 2-process run stopped with --stop-at and resumed, and one whose rank 1 is killed
# (SIGKILL) after its first checkpoint set, then resumed, both end with one process's folder; the
# killed run's other rank says it was stopped and names the usable checkpoint; a resume on 3
# processes is refused naming 2. Load balance: the box cut across gravity's axis (1×2×1) moves its
# plane as the spheres fall and still gives one process's bits.
# Usage: scripts/check-mpi.sh [GRAINS_BINARY]   (built with `--features mpi`; default target/release/grains)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
GRAINS_ARG="${1:-target/release/grains}"
if [ ! -x "$GRAINS_ARG" ]; then
  echo "check-mpi: ERROR: grains binary '$GRAINS_ARG' not found or not executable" >&2
  exit 2
fi
GRAINS=$(realpath "$GRAINS_ARG")
command -v mpirun >/dev/null || { echo "check-mpi: ERROR: mpirun not found (apt-get install openmpi-bin)" >&2; exit 2; }
MPIRUN=(mpirun --oversubscribe)
if [ "$(id -u)" = 0 ]; then MPIRUN+=(--allow-run-as-root); fi
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail=0

same_folders() { # ONE RANKS WHAT
  local diffs
  diffs=$(diff -rq "$1" "$2" | grep -v -e '/run.log ' -e '/.grains.lock ' || true)
  if [ -n "$diffs" ]; then
    echo "FAIL $3: the folder differs from one process's:"; echo "$diffs"; fail=1
  elif ! grep -q '^status: completed' "$2/run.log"; then
    echo "FAIL $3: run.log does not say completed"; fail=1
  else
    echo "ok   $3: $(find "$2" -type f | wc -l) files, all but run.log identical to one process's"
  fi
}

one_and_ranks() { # NAME NP WHAT: $WORK/NAME.toml in one process and on NP, the folders compared
  "$GRAINS" run "$WORK/$1.toml" -o "$WORK/$1-1" >/dev/null
  if "${MPIRUN[@]}" -np "$2" "$GRAINS" run "$WORK/$1.toml" -o "$WORK/$1-$2" >"$WORK/$1-$2.log" 2>&1; then
    same_folders "$WORK/$1-1" "$WORK/$1-$2" "$3"
  else
    echo "FAIL $3:"; cat "$WORK/$1-$2.log"; fail=1
  fi
}

same_but_checkpoints() { # ONE RANKS WHAT: as same_folders, without the checkpoints (one file a
  # process, one a rank) and the manifests that list them
  rm -rf "$WORK/cmp-a" "$WORK/cmp-b"
  cp -r "$1" "$WORK/cmp-a"; cp -r "$2" "$WORK/cmp-b"
  rm -rf "$WORK"/cmp-?/checkpoints "$WORK"/cmp-?/.grains-manifest
  same_folders "$WORK/cmp-a" "$WORK/cmp-b" "$3"
}

for scene in scripts/mpi/box.toml examples/tutorial.toml; do
  name=$(basename "$scene" .toml)
  "$GRAINS" run "$ROOT/$scene" -o "$WORK/$name-1" >/dev/null
  for np in 2 4; do
    t0=$(date +%s%N)
    "${MPIRUN[@]}" -np "$np" "$GRAINS" run "$ROOT/$scene" -o "$WORK/$name-$np" >"$WORK/$name-$np.log" 2>&1 \
      || { echo "FAIL $name on $np processes:"; cat "$WORK/$name-$np.log"; fail=1; continue; }
    t1=$(date +%s%N)
    same_folders "$WORK/$name-1" "$WORK/$name-$np" "$name on $np processes ($(( (t1 - t0) / 1000000 )) ms)"
  done
done

# A pour across the cut (radii 4–6 mm, above the lattice's 5 mm) places what one process places.
cp scripts/mpi/box.toml "$WORK/pour.toml"
printf '[[pour]]\nregion = { shape = "box", min = [0.01, 0.13, 0.01], max = [0.11, 0.19, 0.11] }\nrate = 20000\ncount = 200\nsize = { distribution = "uniform", min = 0.004, max = 0.006 }\nvelocity = [0.0, -0.5, 0.0]\n' >>"$WORK/pour.toml"
one_and_ranks pour 2 "a pour on 2 processes"

# The contact network (contacts.pvd and a .vtp a frame) gathered from the processes.
cp scripts/mpi/box.toml "$WORK/net.toml"
printf 'contacts = true\n' >>"$WORK/net.toml"
one_and_ranks net 3 "the contact network on 3 processes"

# --profile on 2 processes: the folder of one unprofiled process (the profiled force path gives the
# same bits), and process 0 prints a table with a column per process, also at the end of run.log.
if "${MPIRUN[@]}" -np 2 "$GRAINS" run "$WORK/net.toml" -o "$WORK/prof" --profile >"$WORK/prof.log" 2>&1 \
  && grep -q '^  stage | process 0 | process 1$' "$WORK/prof.log" \
  && grep -q 'profile (wall time per stage and process' "$WORK/prof/run.log"; then
  same_folders "$WORK/net-1" "$WORK/prof" "--profile on 2 processes ($(grep -m1 'particle-particle contacts' "$WORK/prof.log" | cut -c1-90))"
else
  echo "FAIL --profile on 2 processes: no table with a column per process, or none in run.log:"
  cat "$WORK/prof.log"; fail=1
fi

# --render on 2 processes: once MPI has ended, process 0 plots and renders the folder; the plots and
# the frames' PNGs are the bytes of one process's `grains run --render` (the MP4's container is left
# out: ffmpeg's output is not compared byte for byte).
"$GRAINS" run "$ROOT/scripts/mpi/box.toml" -o "$WORK/rend-1" --render >"$WORK/rend-1.log" 2>&1
if "${MPIRUN[@]}" -np 2 "$GRAINS" run "$ROOT/scripts/mpi/box.toml" -o "$WORK/rend-2" --render >"$WORK/rend-2.log" 2>&1 \
  && ls "$WORK/rend-2"/render/frame_*.png >/dev/null 2>&1 && ls "$WORK/rend-2"/plots/*.png >/dev/null 2>&1; then
  rm -f "$WORK"/rend-?/render/movie.mp4
  same_folders "$WORK/rend-1" "$WORK/rend-2" "--render on 2 processes ($(ls "$WORK/rend-2"/render/frame_*.png | wc -l) frames and $(ls "$WORK/rend-2"/plots/*.png | wc -l) plots)"
else
  echo "FAIL --render on 2 processes: no frames or plots:"; cat "$WORK/rend-2.log"; fail=1
fi

# Checkpoints per rank: --stop-at then --resume; a killed rank; another number of processes.
sed -e 's/^steps = 3000/steps = 4000/' -e 's/^motion_every = 100/motion_every = 100\ncheckpoint_every = 500/' \
  scripts/mpi/box.toml >"$WORK/ck.toml"
"$GRAINS" run "$WORK/ck.toml" -o "$WORK/ck-1" >/dev/null
if "${MPIRUN[@]}" -np 2 "$GRAINS" run "$WORK/ck.toml" -o "$WORK/ck-2" --stop-at 1700 >"$WORK/ck-2.log" 2>&1 \
  && "${MPIRUN[@]}" -np 2 "$GRAINS" run --resume "$WORK/ck-2" >>"$WORK/ck-2.log" 2>&1; then
  same_but_checkpoints "$WORK/ck-1" "$WORK/ck-2" "stopped at step 1700 on 2 processes and resumed"
else
  echo "FAIL stop and resume on 2 processes:"; cat "$WORK/ck-2.log"; fail=1
fi
set +e
"${MPIRUN[@]}" -np 2 "$GRAINS" run "$WORK/ck.toml" -o "$WORK/kill" >"$WORK/kill.log" 2>&1 &
job=$!
first="$WORK/kill/checkpoints/checkpoint_000000000500.rank0001-of0002.ckpt"
for _ in $(seq 1 600); do [ -e "$first" ] && break; sleep 0.1; done
victim=$(pgrep -f "grains run $WORK/ck.toml -o $WORK/kill" | sort -n | tail -1)
[ -n "$victim" ] && kill -9 "$victim"
wait "$job"
code=$?
set -e
if [ "$code" != 0 ] && grep -q 'error (process 0 of 2): stopped by SIGTERM or SIGINT' "$WORK/kill.log" \
  && grep -q 'the last checkpoint, at step [0-9]*, is usable' "$WORK/kill.log"; then
  echo "ok   a killed rank: mpirun exit $code; $(grep -o 'error (process 0 of 2).*' "$WORK/kill.log" | cut -c1-60)…"
else
  echo "FAIL a killed rank (pid ${victim:-none}): exit $code, or no message naming the last checkpoint:"
  cat "$WORK/kill.log"; fail=1
fi
set +e
"${MPIRUN[@]}" -np 3 "$GRAINS" run --resume "$WORK/kill" >"$WORK/kill-3.log" 2>&1
code3=$?
set -e
if [ "$code3" != 0 ] && grep -q 'were written by a run on 2 processes' "$WORK/kill-3.log"; then
  echo "ok   resume on 3 processes refused: it names 2"
else
  echo "FAIL resume on 3 processes: exit $code3:"; cat "$WORK/kill-3.log"; fail=1
fi
if "${MPIRUN[@]}" -np 2 "$GRAINS" run --resume "$WORK/kill" >"$WORK/kill-r.log" 2>&1; then
  same_but_checkpoints "$WORK/ck-1" "$WORK/kill" "killed rank, resumed on 2 processes ($(grep -o 'from its checkpoint at step [0-9]*' "$WORK/kill-r.log"))"
else
  echo "FAIL resume after a killed rank:"; cat "$WORK/kill-r.log"; fail=1
fi

# Load balance: cut across gravity (y), the spheres fall into the lower slab; the plane follows.
sed -e 's/^steps = 3000/steps = 5000/' -e 's/^gravity = .*/&\ndecomposition = [1, 2, 1]/' scripts/mpi/box.toml >"$WORK/bal.toml"
one_and_ranks bal 2 "load balance on 2 processes (1×2×1)"
if [ -f "$WORK/bal-2/run.log" ]; then
  moved=$(grep -o 'planes moved [0-9]* times' "$WORK/bal-2/run.log" | grep -o '[0-9]*' || echo 0)
  if [ "${moved:-0}" -ge 1 ]; then
    echo "ok   load balance: $(grep '^load balance' "$WORK/bal-2/run.log")"
  else
    echo "FAIL load balance: the planes never moved:"; cat "$WORK/bal-2/run.log"; fail=1
  fi
fi
exit $fail
