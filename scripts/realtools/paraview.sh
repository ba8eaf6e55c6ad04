#!/usr/bin/env bash
# Real-tool check of the ParaView side of grains (ParaView 5.11: pvbatch, under xvfb-run).
#
#   scripts/realtools/paraview.sh [BIN]        BIN: the grains binary (default target/release/grains)
#
# 1. Runs the tutorial case and a 1,000-particle box (a 10×10×10 lattice in six walls, 2,000 steps).
# 2. `BIN paraview DIR`, then renders DIR/view.py headless with pvbatch and checks the pictures:
#    the tutorial sphere's pixel area against the one the camera framing predicts, red at t = 0
#    (0.5 m/s, the top of the baked colour range) and blue at the end (at rest); coloured spheres
#    in the box picture; an animation at 50 fps (checked with ffprobe when there).
# 3. Runs probes/pv_probe.py on DIR/particles.pvd, DIR/output/ (ptcl.vtk.series) and
#    DIR/walls.pvd, and checks the number of time steps against steps/output_frequency (+1),
#    real times ending at steps·Δt, the point counts and the arrays.
# Prints every figure it checks; exits 1 on the first failure.
#
# Environment (the probe is probes/pv_probe.py beside this script):
# VIDEO_CHECK (video_check.sh), KEEP=1 keeps the temp folder, PV_RUNS="TUT_DIR BOX_DIR" checks
# existing run folders instead of running BIN run (to test against synthetic folders).
set -uo pipefail

BIN=${1:-target/release/grains}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
case "$BIN" in /*) ;; *) BIN="$PWD/$BIN" ;; esac
PV_CHECK="$(cd "$(dirname "$0")" && pwd)/probes/pv_probe.py"
VIDEO_CHECK="$(cd "$(dirname "$0")" && pwd)/probes/video_probe.sh"
PY=/usr/bin/python3 # pyenv's python3 may not have the modules; Debian's has tomllib and PIL
[ -x "$PY" ] || PY=python3

T=$(mktemp -d "${TMPDIR:-/tmp}/grains-paraview.XXXXXX")
if [ "${KEEP:-0}" = 1 ]; then echo "temp folder: $T (kept)"; else trap 'rm -rf "$T"' EXIT; fi

fail() { echo "FAIL: $*"; exit 1; }
need() { command -v "$1" >/dev/null 2>&1 || fail "$1 is not installed ($2)"; }
need pvbatch "apt-get install paraview python3-paraview"
need xvfb-run "apt-get install xvfb xauth"
[ -x "$BIN" ] || fail "no grains binary at $BIN (cargo build --release)"
[ -f "$PV_CHECK" ] || fail "no pv_probe.py at $PV_CHECK"

# pvbatch now and then aborts at the first render under Xvfb ("bad X server connection",
# pvbatch under Xvfb crashes now and then): retry a crash (rc ≥ 128), not a script error.
pvbatch_x() {
    local rc a
    for a in 1 2 3 4 5; do
        xvfb-run -a -s "-screen 0 1280x1024x24" pvbatch "$@"
        rc=$?
        [ $rc -lt 128 ] && return $rc
        echo "  (pvbatch crashed, rc $rc, attempt $a of 5)" >&2
        sleep $((2 * a)) # let the last Xvfb go before the next display is picked
    done
    return $rc
}

echo "== grains ParaView check: $BIN, $(pvbatch --version 2>/dev/null | head -n 1)"

# --- the runs ---------------------------------------------------------------------------------
cat >"$T/box.toml" <<'EOF'
# 1,000 glass beads (r = 5 mm) on a 10×10×10 lattice falling in a closed box of six walls.
[simulation]
time_step = 5e-5              # s (π/10·√(m/k_n) ≈ 1.1e-4 s)
steps = 2000
gravity = [0.0, -9.81, 0.0]   # m/s²

[[material]]
name = "glass"
density = 2500.0              # kg/m³
normal_stiffness = 10000.0    # N/m
restitution = 0.5
sliding_friction = 0.3

[[wall]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
[[wall]]
name = "lid"
point = [0.0, 0.2, 0.0]
normal = [0.0, -1.0, 0.0]
[[wall]]
name = "left"
point = [-0.001, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
[[wall]]
name = "right"
point = [0.121, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]
[[wall]]
name = "back"
point = [0.0, 0.0, -0.001]
normal = [0.0, 0.0, 1.0]
[[wall]]
name = "front"
point = [0.0, 0.0, 0.121]
normal = [0.0, 0.0, -1.0]

[[lattice]]
min = [0.0, 0.02, 0.0]        # m
max = [0.12, 0.14, 0.12]      # m: (0.12 − 2·0.005)/0.012 → 10 per axis
spacing = 0.012               # m
radius = 0.005                # m
random_velocity = 0.05        # m/s

[output]
output_frequency = 100
EOF

if [ -n "${PV_RUNS:-}" ]; then
    read -r TUT BOX <<<"$PV_RUNS"
    echo "using existing run folders: $TUT $BOX"
else
    TUT="$T/tut"
    BOX="$T/box"
    s=$(date +%s%N)
    (cd "$ROOT" && "$BIN" run examples/tutorial.toml --out "$TUT") >"$T/tut_run.log" 2>&1 ||
        { tail -n 20 "$T/tut_run.log"; fail "grains run examples/tutorial.toml"; }
    e=$(date +%s%N)
    echo "tutorial run: $(( (e - s) / 1000000 )) ms"
    s=$(date +%s%N)
    "$BIN" run "$T/box.toml" --out "$BOX" >"$T/box_run.log" 2>&1 ||
        { tail -n 20 "$T/box_run.log"; fail "grains run box.toml (1,000 particles)"; }
    e=$(date +%s%N)
    echo "1,000-particle run: $(( (e - s) / 1000000 )) ms"
fi

# --- grains paraview + view.py ------------------------------------------------------------
for D in "$TUT" "$BOX"; do
    "$BIN" paraview "$D" >"$T/paraview.log" 2>&1 || { cat "$T/paraview.log"; fail "grains paraview $D"; }
    head -n 1 "$T/paraview.log"
    [ -f "$D/view.py" ] || fail "$D/view.py not written"
    "$PY" -m py_compile "$D/view.py" || fail "$D/view.py is not valid Python"
done

render() { # render DIR OUT.png JSON_OUT [view.py options]
    local d=$1 png=$2 js=$3
    shift 3
    local s e
    s=$(date +%s%N)
    pvbatch_x "$d/view.py" --png "$png" "$@" >"$js.out" 2>"$js.err" || { tail -n 15 "$js.err"; fail "pvbatch view.py --png $png $*"; }
    e=$(date +%s%N)
    grep '^VIEW_JSON: ' "$js.out" | cut -d' ' -f2- >"$js"
    [ -s "$js" ] || { tail -n 15 "$js.err"; fail "view.py printed no VIEW_JSON line"; }
    [ -s "$png" ] || fail "no PNG at $png"
    echo "rendered $(basename "$png") ($*) in $(( (e - s) / 1000000 )) ms"
}
render "$TUT" "$T/tut_first.png" "$T/tut_first.json" --time 0 --no-legend --size 800x600
render "$TUT" "$T/tut_last.png" "$T/tut_last.json" --no-legend --size 800x600
render "$TUT" "$T/tut_legend.png" "$T/tut_legend.json"
render "$BOX" "$T/box_last.png" "$T/box_last.json" --no-legend --size 800x600
render "$BOX" "$T/box_legend.png" "$T/box_legend.json"

# --- pv_check ---------------------------------------------------------------------------------
pvc() { # pvc INPUT OUT.json
    pvbatch "$PV_CHECK" "$1" >"$2" 2>"$2.err"
    local rc=$?
    [ $rc -eq 0 ] || { cat "$2"; tail -n 10 "$2.err"; fail "pv_probe.py $1 (rc $rc)"; }
}
pvc "$TUT/particles.pvd" "$T/pvc_tut_pvd.json"
pvc "$TUT/output" "$T/pvc_tut_vtk.json"
pvc "$TUT/walls.pvd" "$T/pvc_tut_walls.json"
pvc "$BOX/particles.pvd" "$T/pvc_box_pvd.json"
pvc "$BOX/output" "$T/pvc_box_vtk.json"
pvc "$BOX/walls.pvd" "$T/pvc_box_walls.json"

# --- the checks -------------------------------------------------------------------------------
cat >"$T/check.py" <<'EOF'
import json, math, sys, tomllib

T, TUT, BOX = sys.argv[1:4]
failures = []


def check(ok, what):
    print(("  ok   " if ok else "  FAIL ") + what)
    if not ok:
        failures.append(what)


def load(p):
    with open(p) as f:
        return json.load(f)


def scene(d):
    with open(d + "/scene.toml", "rb") as f:
        s = tomllib.load(f)
    sim, out = s["simulation"], s.get("output", {})
    of = out.get("output_frequency", 100)
    return sim["steps"], of, sim["time_step"], len(s.get("wall", []))


def pixels(png):
    """RGB tuples of a PNG, with PIL or else VTK (pvpython)."""
    try:
        from PIL import Image
        im = Image.open(png).convert("RGB")
        return im.size, list(im.getdata())
    except ImportError:
        from vtkmodules.vtkIOImage import vtkPNGReader
        r = vtkPNGReader()
        r.SetFileName(png)
        r.Update()
        img = r.GetOutput()
        w, h, _ = img.GetDimensions()
        a = img.GetPointData().GetScalars()
        n = a.GetNumberOfComponents()
        return (w, h), [tuple(int(a.GetComponent(i, c)) for c in range(3)) for i in range(w * h)]


def sphere_pixels(png):
    """Pixels that differ from the background (the corner pixel) and are coloured (a channel
    spread above 40: the colour map's blues and reds, not the grey walls or the white lines)."""
    (w, h), px = pixels(png)
    bg = px[0]
    sel = [p for p in px if max(abs(p[i] - bg[i]) for i in range(3)) > 30 and max(p) - min(p) > 40]
    mean = [sum(p[i] for p in sel) / len(sel) for i in range(3)] if sel else [0, 0, 0]
    return (w, h), bg, len(sel), mean


print("== tutorial pictures (%s)" % TUT)
_, of_t, dt_t, _ = scene(TUT)
for name, want in (("tut_first", "red"), ("tut_last", "blue")):
    v = load("%s/%s.json" % (T, name))
    (w, h), bg, n, mean = sphere_pixels("%s/%s.png" % (T, name))
    # The sphere's radius in pixels: r / (parallel scale = half the view height in m) · h/2.
    r_px = 0.01 / v["parallel_scale"] * h / 2
    area = math.pi * r_px ** 2
    print("  %s: t = %s s, %dx%d, background %s, %d coloured pixels, disc of r = %.1f px: %.0f px, "
          "mean colour (%.0f, %.0f, %.0f)" % (name, v["time"], w, h, bg, n, r_px, area, *mean))
    # The Sphere shader darkens the rim to black, which the saturation test leaves out.
    check(0.4 * area <= n <= 1.05 * area, "%s: coloured area %d px is 40–105 %% of the disc's %.0f px" % (name, n, area))
    if want == "red":
        check(mean[0] > mean[2] + 40, "%s: red at the top of the colour range (0.5 m/s): R %.0f > B %.0f" % (name, mean[0], mean[2]))
    else:
        check(mean[2] > mean[0] + 40, "%s: blue at rest: B %.0f > R %.0f" % (name, mean[2], mean[0]))
    check(abs(v["lut_range"][1] - 0.5) < 1e-6, "%s: colour range baked in 0 .. %.6g m/s (launch speed 0.5)" % (name, v["lut_range"][1]))

print("== 1,000-particle picture (%s)" % BOX)
v = load(T + "/box_last.json")
(w, h), bg, n, mean = sphere_pixels(T + "/box_last.png")
print("  box_last: t = %s s, %d coloured pixels of %d (%.1f %%), colour range 0 .. %.4g m/s"
      % (v["time"], n, w * h, 100.0 * n / (w * h), v["lut_range"][1]))
check(n > 0.05 * w * h, "box_last: coloured spheres cover more than 5 % of the picture")

for label, d, n_points in (("tutorial", TUT, 1), ("1,000 particles", BOX, 1000)):
    steps, of, dt, n_walls = scene(d)
    t_end = steps * dt
    allowed = {steps // of, steps // of + 1}
    for kind in ("pvd", "vtk"):
        j = load("%s/pvc_%s_%s.json" % (T, "tut" if d == TUT else "box", kind))
        print("== pv_check %s %s: reader %s, %s time steps, times %s, points %s/%s, point arrays %s, |v| range %s"
              % (label, "particles.pvd" if kind == "pvd" else "output/", j.get("reader"), j.get("n_timesteps"),
                 j.get("time_range"), j.get("n_points_first"), j.get("n_points_last"), j.get("point_arrays"),
                 j.get("velocity_magnitude_range_all")))
        check(j.get("n_timesteps") in allowed, "%s %s: %s time steps, steps/output_frequency (+1) = %s"
              % (label, kind, j.get("n_timesteps"), sorted(allowed)))
        check(j.get("times_are_indices") is False, "%s %s: real times, not file indices" % (label, kind))
        # Frame k at step k·output_frequency: with steps/output_frequency + 1 frames they run from
        # 0 to steps·Δt; with steps/output_frequency (formats.md's file count), from 0 to
        # (steps − output_frequency)·Δt.
        times = j.get("times") or []
        n_t = len(times)
        spaced = bool(times) and all(abs(t - k * of * dt) < 1e-9 for k, t in enumerate(times))
        check(spaced, "%s %s: times are k·output_frequency·Δt = k·%g s, k = 0..%d" % (label, kind, of * dt, n_t - 1))
        tr = j.get("time_range") or [None, None]
        t_last = (n_t - 1) * of * dt
        check(tr[1] is not None and abs(tr[1] - t_last) < 1e-9,
              "%s %s: last time %.9g s (%s; steps·Δt = %.9g s)" % (label, kind, tr[1] if tr[1] is not None else float("nan"),
              "the final step has a frame" if n_t == steps // of + 1 else "no frame at the final step", t_end))
        check(j.get("n_points_first") == n_points and j.get("n_points_last") == n_points,
              "%s %s: %s points in the first and last frame" % (label, kind, n_points))
        if kind == "pvd":
            check(j.get("n_cells_first") == n_points, "%s %s: one vertex cell per point (%s cells)" % (label, kind, j.get("n_cells_first")))
        elif j.get("n_cells_first") != n_points:
            # formats.md's layout has no VERTICES: ParaView then draws these files only as Point Gaussian.
            print("  note %s %s: %s cells for %s points (no VERTICES section)" % (label, kind, j.get("n_cells_first"), n_points))
        arrays = j.get("point_arrays") or {}
        if kind == "pvd":
            want = {"id": 1, "radius": 1, "velocity": 3, "angular_velocity": 3, "orientation": 4,
                    "force": 3, "n_contacts": 1, "material": 1}
        else:
            want = {"trans_velocity": 3, "rot_velocity": 3, "radius": 1}
        missing = {k: c for k, c in want.items() if arrays.get(k) != c}
        check(not missing, "%s %s: arrays %s present%s" % (label, kind, sorted(want), "" if not missing else ", wrong: %s" % missing))
        if d == TUT:
            b = j.get("bounds_last") or [float("nan")] * 6
            print("  tutorial %s: last frame at x = %.5f m, y = %.5f m (the tutorial: at rest at x ≈ 0.0521 m)"
                  % (kind, (b[0] + b[1]) / 2, (b[2] + b[3]) / 2))
            vr = j.get("velocity_magnitude_range_all") or [None, None]
            check(vr[1] is not None and abs(vr[1] - 0.5) < 1e-6, "%s %s: largest speed %s m/s = launch speed 0.5" % (label, kind, vr[1]))
    j = load("%s/pvc_%s_walls.json" % (T, "tut" if d == TUT else "box"))
    print("== pv_check %s walls.pvd: %s time steps, %s points, %s cells, cell arrays %s"
          % (label, j.get("n_timesteps"), j.get("n_points_first"), j.get("n_cells_first"), j.get("cell_arrays")))
    check(j.get("n_cells_first") == n_walls and j.get("n_points_first") == 4 * n_walls,
          "%s walls: %d quads (%d points) for %d walls" % (label, j.get("n_cells_first") or 0, j.get("n_points_first") or 0, n_walls))
    check((j.get("cell_arrays") or {}).get("wall") == 1, "%s walls: cell array `wall`" % label)

print("== %d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
EOF
"$PY" "$T/check.py" "$T" "$TUT" "$BOX" || fail "see above"

# --- an animation -------------------------------------------------------------------------------
s=$(date +%s%N)
pvbatch_x "$BOX/view.py" --animation "$T/box.avi" --size 640x480 >"$T/anim.out" 2>"$T/anim.err" ||
    { tail -n 15 "$T/anim.err"; fail "view.py --animation box.avi"; }
e=$(date +%s%N)
echo "animation box.avi: $(stat -c %s "$T/box.avi") bytes in $(( (e - s) / 1000000 )) ms"
if command -v ffprobe >/dev/null 2>&1 && [ -f "$VIDEO_CHECK" ]; then
    bash "$VIDEO_CHECK" "$T/box.avi" >"$T/video.json" || { cat "$T/video.json"; fail "box.avi is not a decodable video"; }
    "$PY" - "$T/video.json" "$(grep -c . <(grep -o 'DataSet' "$BOX/particles.pvd"))" <<'EOF' || fail "animation"
import json, sys
v = json.load(open(sys.argv[1]))
n = int(sys.argv[2])
print("  box.avi: codec %s, %s frames, %.2f fps, %sx%s" % (v["codec"], v["frame_count"], v["fps"] or 0, v["width"], v["height"]))
ok = v["frame_count"] == n and abs((v["fps"] or 0) - 50) < 1e-6
print(("  ok   " if ok else "  FAIL ") + "one video frame per output frame (%d) at 50 fps" % n)
sys.exit(0 if ok else 1)
EOF
else
    echo "  (ffprobe or video_check.sh missing: video not decoded)"
fi

echo "PASS: ParaView check"
