#!/usr/bin/env bash
# Real-tool check of the example scenes (ParaView 5.11's pvbatch, under xvfb-run): a reduced run of
# each of pile, hopper, drum, packing and bench (2000 steps, a frame every 500), then
# probes/pv_probe.py on its particles.pvd and walls.pvd. Checks that ParaView opens both with real
# times (5 steps ending at 2000·Δt, not file indices), that the walls have cells (finite walls as
# triangles, planes as quads) and that the particle count in the last frame is the run's.
#
#   scripts/realtools/examples.sh [BIN]        BIN: the grains binary (default target/release/grains)
set -uo pipefail
BIN=${1:-target/release/grains}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
case "$BIN" in /*) ;; *) BIN="$PWD/$BIN" ;; esac
PV_CHECK="$(cd "$(dirname "$0")" && pwd)/probes/pv_probe.py"
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
T=$(mktemp -d "${TMPDIR:-/tmp}/grains-examples.XXXXXX")
if [ "${KEEP:-0}" = 1 ]; then echo "temp folder: $T (kept)"; else trap 'rm -rf "$T"' EXIT; fi
fail() { echo "FAIL: $*"; exit 1; }
command -v pvbatch >/dev/null 2>&1 || fail "pvbatch is not installed (apt-get install paraview python3-paraview)"
command -v xvfb-run >/dev/null 2>&1 || fail "xvfb-run is not installed (apt-get install xvfb xauth)"
[ -x "$BIN" ] || fail "no grains binary at $BIN (cargo build --release)"

probe() { # probe INPUT OUT.json: pv_probe.py under pvbatch, retrying a crash of pvbatch under Xvfb
    local rc a
    for a in 1 2 3 4 5; do
        xvfb-run -a -s "-screen 0 1280x1024x24" pvbatch "$PV_CHECK" "$1" >"$2" 2>"$2.err"
        rc=$?
        [ $rc -lt 128 ] && break
        echo "  (pvbatch crashed, rc $rc, attempt $a of 5)" >&2
        sleep $((2 * a))
    done
    [ $rc -eq 0 ] || { cat "$2"; tail -n 10 "$2.err"; fail "pv_probe.py $1 (rc $rc)"; }
}

cp -r "$ROOT/examples" "$T/examples"
for name in pile hopper drum packing bench; do
    scene="$T/examples/$name.toml"
    # The reduced run: 2000 steps, a frame every 500 (the scenes' other keys unchanged).
    sed -i -E 's/^steps = [0-9]+/steps = 2000/; s/^output_frequency = [0-9]+/output_frequency = 500/' "$scene"
    "$BIN" run "$scene" --out "$T/run_$name" >"$T/$name.log" 2>&1 || { tail -n 5 "$T/$name.log"; fail "$name: grains run"; }
    dt=$("$PY" -c "import tomllib,sys; print(tomllib.load(open(sys.argv[1],'rb'))['simulation']['time_step'])" "$scene")
    probe "$T/run_$name/particles.pvd" "$T/$name.particles.json"
    probe "$T/run_$name/walls.pvd" "$T/$name.walls.json"
    n_last=$(tail -n 1 "$T/run_$name/stats.csv" | cut -d, -f3)
    "$PY" - "$T/$name.particles.json" "$T/$name.walls.json" "$dt" "$n_last" "$name" <<'PYEOF' || exit 1
import json, sys
p, w = (json.load(open(f)) for f in sys.argv[1:3])
dt, n_last, name = float(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
end = 2000 * dt
ok = True
def check(what, good, shown):
    global ok
    print("  %s %s: %s %s" % (name, what, shown, "ok" if good else "FAIL"))
    ok &= good
for kind, d in (("particles.pvd", p), ("walls.pvd", w)):
    check(kind + " time steps", d["n_timesteps"] == 5, d["n_timesteps"])
    check(kind + " real times", not d["times_are_indices"] and abs(d["time_range"][1] - end) <= 1e-9 * end, d["time_range"])
check("walls cells", w["n_cells_first"] > 0, w["n_cells_first"])
check("particles in the last frame = stats.csv", p["n_points_last"] == n_last, (p["n_points_last"], n_last))
sys.exit(0 if ok else 1)
PYEOF
    echo "== $name: ParaView opens particles and walls with real times"
done
echo "PASS: examples open in ParaView"
