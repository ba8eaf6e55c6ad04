#!/usr/bin/env bash
# Real-tool check of the ParaView side of grains (ParaView 5.11: pvbatch, and the GUI `paraview`,
# under xvfb-run).
#
#   scripts/realtools/paraview.sh [BIN]        BIN: the grains binary (default target/release/grains)
#
# 1. Runs the tutorial case and a 1,000-particle box (a 10×10×10 lattice in six walls, 2,000 steps,
#    with the contact network: [output] contacts = true).
# 2. `BIN paraview DIR`, then renders DIR/view.py headless with pvbatch and checks the pictures:
#    the tutorial sphere's pixel area against the one the camera framing predicts, red at t = 0
#    (0.5 m/s, the top of the baked colour range) and blue at the end (at rest); coloured spheres
#    in the box picture; an animation at 50 fps (checked with ffprobe when there).
# 3. The GUI: `paraview --script` runs the tutorial's view.py (through probes/pv_gui_probe.py) and
#    the animation scene must play one frame per data time step (steps/output_frequency (+1)
#    frames, "Snap To TimeSteps"), stepping from each time step to the next.
# 4. The views: the tutorial's side view along −Z; the box's three-quarter view from the shared
#    direction (30° up, 35° round) with the walls whose particle side faces away from the camera
#    left out, every corner of the framing box inside the picture, an axes grid in m; colour
#    ranges baked into view.py equal to ParaView's own ranges over every frame; times for people
#    without float noise.
# 5. Runs probes/pv_probe.py on DIR/particles.pvd, DIR/output/ (ptcl.vtk.series) and
#    DIR/walls.pvd, and checks the number of time steps against steps/output_frequency (+1),
#    real times ending at steps·Δt, the point counts and the arrays; and probes/pv_contacts_probe.py
#    on the box's contacts.pvd (skipped when a run has none): its arrays, the line ends at the
#    particle centres, overlap, force split and sliding at μ, and the force-chain picture.
# Prints every figure it checks; exits 1 on the first failure.
#
# Environment (the probes are in probes/ beside this script):
# VIDEO_CHECK (video_check.sh), KEEP=1 keeps the temp folder, PV_RUNS="TUT_DIR BOX_DIR" checks
# existing run folders instead of running BIN run (to test against synthetic folders),
# NO_GUI=1 skips the GUI check.
set -uo pipefail

BIN=${1:-target/release/grains}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
case "$BIN" in /*) ;; *) BIN="$PWD/$BIN" ;; esac
PROBES="$(cd "$(dirname "$0")" && pwd)/probes"
PV_CHECK="$PROBES/pv_probe.py"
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
contacts = true               # the contact network: contacts.pvd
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
    head -n 1 "$T/paraview.log" >>"$T/paraview_messages.log"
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
render "$BOX" "$T/box_force.png" "$T/box_force.json" --color-by force --size 800x600
render "$BOX" "$T/box_contacts_t0.png" "$T/box_contacts_t0.json" --contacts --time 0 --no-legend --size 640x480
if [ -f "$BOX/contacts.pvd" ]; then
    render "$BOX" "$T/box_contacts.png" "$T/box_contacts.json" --contacts
fi

# --- the GUI: paraview --script view.py, then the animation scene ------------------------------
# ParaView 5.11's modal Welcome dialog would wait for a click at the first animation tick: the
# GUI runs with its own settings, which turn it off (and keep the user's settings out).
gui() { # gui DIR OUT.json [PNG]
    local d=$1 js=$2 png=${3:-} rc a s e
    mkdir -p "$T/gui-config/ParaView"
    printf '[General]\nGeneralSettings.ShowWelcomeDialog=false\n' >"$T/gui-config/ParaView/ParaView5.11.0.ini"
    for a in 1 2 3; do
        rm -f "$js"
        s=$(date +%s%N)
        XDG_CONFIG_HOME="$T/gui-config" GRAINS_VIEW_PY="$d/view.py" GRAINS_GUI_OUT="$js" GRAINS_GUI_PNG="$png" \
            timeout 180 xvfb-run -a -s "-screen 0 1280x1024x24" paraview --script="$PROBES/pv_gui_probe.py" \
            >"$js.log" 2>&1
        rc=$?
        e=$(date +%s%N)
        [ -s "$js" ] && break
        echo "  (the GUI wrote no $js, rc $rc, attempt $a of 3)" >&2
        tail -n 5 "$js.log" >&2
        sleep $((2 * a))
    done
    [ -s "$js" ] || fail "paraview --script (GUI) on $d/view.py"
    echo "GUI ran $d/view.py in $(( (e - s) / 1000000 )) ms"
}
if [ "${NO_GUI:-0}" = 1 ]; then
    echo "(NO_GUI=1: the GUI check is skipped)"
else
    need paraview "apt-get install paraview"
    gui "$TUT" "$T/gui_tut.json" "$T/gui_tut.png"
fi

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
for nd in "tut:$TUT" "box:$BOX"; do
    n=${nd%%:*}
    D=${nd#*:}
    pvbatch "$PROBES/pv_contacts_probe.py" "$D" >"$T/pvc_${n}_contacts.json" 2>"$T/pvc_${n}_contacts.err" ||
        { tail -n 10 "$T/pvc_${n}_contacts.err"; fail "pv_contacts_probe.py $D"; }
done

# --- the checks -------------------------------------------------------------------------------
cat >"$T/check.py" <<'EOF'
import json, math, sys, tomllib

T, TUT, BOX = sys.argv[1:4]
NO_GUI = len(sys.argv) > 4 and sys.argv[4] == "1"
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
    print("  %s: t = %.12g s, %dx%d, background %s, %d coloured pixels, disc of r = %.1f px: %.0f px, "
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
print("  box_last: t = %.12g s, %d coloured pixels of %d (%.1f %%), colour range 0 .. %.4g m/s"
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

# --- the views, the colour ranges, the GUI, the contact network ---------------------------------
import ast
import glob
import re
import xml.etree.ElementTree as ET


def baked(d):
    """The literal assignments view.py was written with."""
    with open(d + "/view.py") as f:
        tree = ast.parse(f.read())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            try:
                out[node.targets[0].id] = ast.literal_eval(node.value)
            except ValueError:
                pass
    return out


def pvd_times(path):
    return sorted(float(e.get("timestep")) for e in ET.parse(path).getroot().iter("DataSet"))


def close(a, b, tol):
    return a is not None and b is not None and abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def scene_toml(d):
    with open(d + "/scene.toml", "rb") as f:
        return tomllib.load(f)


print("== times for people (grains paraview and view.py messages)")
msgs = open(T + "/paraview_messages.log").read().splitlines()
for f in sorted(glob.glob(T + "/*.json.out")):
    msgs += [l for l in open(f).read().splitlines() if l.startswith("view.py: ")]
noise = re.compile(r"\d\.\d*(0{7,}|9{7,})\d")
for m in msgs:
    print("  " + m[:160])
check(msgs and not any(noise.search(m) for m in msgs), "no float noise (like 0.30000000000000004) in %d messages" % len(msgs))
tt = pvd_times(TUT + "/particles.pvd")
want = "t = %s to %s s" % ("%.12g" % tt[0], "%.12g" % tt[-1])
check(any(want in m for m in msgs), "view.py says the tutorial's time span as `%s`" % want)

print("== the tutorial's side view")
for name in ("tut_legend", "tut_last"):
    v = load("%s/%s.json" % (T, name))
    cd = unit([p - f for p, f in zip(v["camera_position"], v["camera_focal_point"])])
    print("  %s: view %s, camera direction %s, up %s, walls shown %s, axes grid %s"
          % (name, v["view"], ["%.4f" % x for x in cd], v["camera_view_up"], v.get("walls_shown"), v["axes_grid"]))
    check(v["view"] == "side" and max(abs(cd[0]), abs(cd[1])) < 1e-9 and cd[2] > 0 and v["camera_view_up"] == [0.0, 1.0, 0.0],
          "%s: looks along -Z with y up (the tutorial's view)" % name)
    check(v.get("walls_shown") == [0], "%s: the floor is drawn" % name)
b_tut = baked(TUT)
g = load(T + "/tut_legend.json")["axes_grid"]
check(g["visible"] == 1 and g["titles"] == ["x (m)", "y (m)", "z (m)"] and all(close(a, b, 1e-12) for a, b in zip(g["bounds"], b_tut["BOUNDS"])),
      "tutorial: axes grid with titles in m over the particles' box %s" % ["%.4g" % x for x in b_tut["BOUNDS"]])
g = load(T + "/box_legend.json")["axes_grid"]
check(g["visible"] == 1 and g["titles"] == ["x (m)", "y (m)", "z (m)"] and all(close(a, b, 1e-12) for a, b in zip(g["bounds"], baked(BOX)["FRAME_BOUNDS"])),
      "box: axes grid with titles in m over the framing box (particles and walls)")
check(load(T + "/tut_last.json")["axes_grid"]["visible"] == 0, "tutorial --no-legend: no axes grid")

print("== the box's three-quarter view (%s)" % BOX)
sb = scene_toml(BOX)
grav = sb["simulation"]["gravity"]
check(unit(grav) == [0.0, -1.0, 0.0], "box: gravity along -y, so up is +y")
el, az = math.radians(30), math.radians(35)
d = [math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az)]  # 30° up, 35° from +z to +x
walls = sb.get("wall", [])
front = [k for k, w in enumerate(walls) if dot(unit(w["normal"]), d) < 0]
names = [walls[k]["name"] for k in front]
b_box = baked(BOX)
for name in ("box_legend", "box_last", "box_force"):
    v = load("%s/%s.json" % (T, name))
    cd = unit([p - f for p, f in zip(v["camera_position"], v["camera_focal_point"])])
    print("  %s: view %s, camera direction %s (want %s), front walls %s, walls shown %s"
          % (name, v["view"], ["%.4f" % x for x in cd], ["%.4f" % x for x in d], v["front_walls"], v["walls_shown"]))
    check(v["view"] == "three-quarter" and max(abs(a - b) for a, b in zip(cd, d)) < 1e-9,
          "%s: three-quarter camera from 30° up, 35° round from +z" % name)
    check(v["front_walls"] == front and names == ["lid", "right", "front"],
          "%s: the walls facing away from the camera are %s (%s)" % (name, front, ", ".join(names)))
    check(v["walls_shown"] == [k for k in range(len(walls)) if k not in front],
          "%s: only the walls behind are drawn: %s" % (name, v["walls_shown"]))
    # Every corner of the framing box projects inside the picture (the left 80 % with the legend).
    fwd = unit([f - p for p, f in zip(v["camera_position"], v["camera_focal_point"])])
    up = unit([u - dot(v["camera_view_up"], fwd) * x for u, x in zip(v["camera_view_up"], fwd)])
    right = cross(fwd, up)
    w, h = v["view_size"]
    fb = b_box["FRAME_BOUNDS"]
    worst = 0.0
    for i in (0, 1):
        for j in (2, 3):
            for k in (4, 5):
                rel = [c - p for c, p in zip((fb[i], fb[j], fb[k]), v["camera_position"])]
                z = dot(rel, fwd)
                x = dot(rel, right) / (z * math.tan(math.radians(15)) * w / h)
                y = dot(rel, up) / (z * math.tan(math.radians(15)))
                usable = 1.0 if v["axes_grid"]["visible"] == 0 else 0.8
                worst = max(worst, abs(y), (x + 1) / usable - 1 if x > -1 else abs(x))
    check(worst <= 1.0, "%s: every corner of the framing box is in the picture (worst %.3f of the half-size)" % (name, worst))
pb = load(T + "/pvc_box_pvd.json")
pw = load(T + "/pvc_box_walls.json")
fb = b_box["FRAME_BOUNDS"]
ba = pb["bounds_all"]
r = 0.005
inside = all(fb[2 * a] <= ba[2 * a] - r + 1e-12 and fb[2 * a + 1] >= ba[2 * a + 1] + r - 1e-12 for a in range(3))
wb = pw["bounds_last"]
inside_w = all(abs(fb[q] - wb[q]) < 1e-9 or (fb[q] < wb[q] if q % 2 == 0 else fb[q] > wb[q]) for q in range(6))
check(inside and inside_w, "box: the framing box %s holds every particle (centres %s ± 5 mm) and the walls %s"
      % (["%.4f" % x for x in fb], ["%.4f" % x for x in ba], ["%.4f" % x for x in wb]))

print("== colour ranges baked into view.py against ParaView's own ranges over every frame")
for label, d_, j in (("tutorial", TUT, load(T + "/pvc_tut_pvd.json")), ("box", BOX, pb)):
    fields = baked(d_)["FIELDS"]
    ranges = j["array_ranges_all"]
    for name, f in sorted(fields.items()):
        pr = ranges.get(f["array"])
        if pr is None:
            check(False, "%s %s: ParaView finds no array %s" % (label, name, f["array"]))
            continue
        lo, hi = (0.0, pr[1]) if f["magnitude"] else (pr[0], pr[1])
        if not hi > lo:  # a constant field: [0, v], or [0, 1] at 0
            lo, hi = (0.0, hi) if hi > 0 else ((hi, 0.0) if hi < 0 else (0.0, 1.0))
        ok = close(f["range"][0], lo, 1e-9) and close(f["range"][1], hi, 1e-9)
        check(ok, "%s %s: baked range %s, ParaView over all frames %s%s → %s"
              % (label, name, ["%.6g" % x for x in f["range"]], ["%.6g" % x for x in pr], " (|v|)" if f["magnitude"] else "", ["%.6g" % x for x in (lo, hi)]))
check(b_tut["FIELDS"]["speed"]["range"] == [0.0, 0.5], "tutorial: speed 0 .. 0.5 m/s (the launch speed)")
for name, field, title in (("box_legend", "speed", "speed (m/s)"), ("box_force", "force", "contact force (N)")):
    v = load("%s/%s.json" % (T, name))
    check(v["color_by"] == field and v["bar_title"] == title and v["lut_range"] == b_box["FIELDS"][field]["range"],
          "%s: coloured by %s over %s, colour bar `%s`" % (name, v["color_by"], v["lut_range"], v["bar_title"]))

print("== the GUI: paraview --script view.py (tutorial)")
if NO_GUI:
    print("  skipped (NO_GUI=1)")
else:
    g = load(T + "/gui_tut.json")
    check("error" not in g, "GUI: view.py and the probe ran%s" % ("" if "error" not in g else ":\n" + g["error"][-600:]))
    steps, of, dt, _ = scene(TUT)
    print("  GUI: PlayMode %s, NumberOfFrames %s, start %s s, end %s s, %d time keeper steps: the scene plays %s frames; "
          "from the first %s, from the last %s" % (g.get("play_mode"), g.get("number_of_frames"), g.get("start_time"), g.get("end_time"),
          len(g.get("timekeeper_timesteps") or []), g.get("scene_n_frames"), g.get("walk_from_first"), g.get("walk_from_last")))
    check(g.get("play_mode") == "Snap To TimeSteps", "GUI: the animation snaps to the data's time steps")
    check(g.get("scene_n_frames") == len(tt) and len(tt) in (steps // of, steps // of + 1),
          "GUI: Play and Save Animation give %s frames = the %d frames of particles.pvd (steps/output_frequency (+1) = %d (+1))"
          % (g.get("scene_n_frames"), len(tt), steps // of))
    walk = g.get("walk_from_first") or []
    check(len(walk) == 4 and all(abs(a - b) < 1e-12 for a, b in zip(walk, tt[:4])),
          "GUI: from the first frame, Next goes through the data's times %s" % ["%.12g" % x for x in tt[:4]])
    back = g.get("walk_from_last") or []
    check(len(back) == 2 and abs(back[0] - tt[-1]) < 1e-12 and abs(back[1] - tt[-2]) < 1e-12,
          "GUI: from the last frame (%.12g s), Previous goes to %.12g s" % (tt[-1], tt[-2]))
    if g.get("png"):
        (w, h), px = pixels(g["png"])
        left = [p for k, p in enumerate(px) if k % w < 0.7 * w]
        red = sum(1 for p in left if p[0] > 120 and p[0] > p[2] + 80)
        blue = sum(1 for p in left if p[2] > 120 and p[2] > p[0] + 80)
        check(red > 200 and red > 3 * blue, "GUI picture at t = 0: the ball is red (%d red, %d blue pixels in the left 70 %%)" % (red, blue))

print("== the contact network (contacts.pvd)")
for label, d_, key in (("tutorial", TUT, "tut"), ("box", BOX, "box")):
    c = load("%s/pvc_%s_contacts.json" % (T, key))
    if c.get("absent"):
        print("  %s: no contacts.pvd (the scene has no [output] contacts = true): skipped" % label)
        check(baked(d_)["CONTACTS"] is None, "%s: view.py knows of no contact network" % label)
        continue
    print("  %s: reader %s, %d time steps, contacts per step %s … %s, arrays %s, checked steps %s"
          % (label, c["reader"], c["n_timesteps"], c["n_cells"][:3], c["n_cells"][-3:], c["cell_arrays"], c["checked_steps"]))
    pt = pvd_times(d_ + "/particles.pvd")
    check(len(c["times"]) == len(pt) and all(abs(a - b) < 1e-12 for a, b in zip(c["times"], pt)),
          "%s: one contact frame per particle frame, at the same times (%d)" % (label, len(pt)))
    want = {"id_i": 1, "id_j": 1, "normal_force": 1, "tangential_force": 1, "force": 3, "overlap": 1, "sliding": 1}
    got = {k: v[0] for k, v in c["cell_arrays"].items()}
    check(got == want, "%s: cell arrays %s" % (label, sorted(want)))
    types = {k: v[1] for k, v in c["cell_arrays"].items()}
    ok_types = all(types.get(k) == "double" for k in ("normal_force", "tangential_force", "force", "overlap")) \
        and types.get("sliding") == "int" and all(types.get(k) in ("long long", "long", "idtype", "vtkIdType") for k in ("id_i", "id_j"))
    check(ok_types, "%s: Float64 forces and overlap, Int32 sliding, Int64 ids (%s)" % (label, types))
    check(c["lines_only"] and all(p == 2 * n for p, n in zip(c["n_points"], c["n_cells"])), "%s: one line of two points per contact" % label)
    check(c["n_cells"][-1] > 0, "%s: the settled beads touch at the end (%d contacts)" % (label, c["n_cells"][-1]))
    fmax = max(abs(x) for x in c["cell_array_ranges_all"]["normal_force"])
    check(c["max_end_error"] < 1e-9, "%s: line ends at the centres of particles id_i, id_j (largest miss %.3g m)" % (label, c["max_end_error"]))
    check(c["max_overlap_error"] < 1e-9, "%s: |x_i − x_j| = r_i + r_j − overlap (largest error %.3g m)" % (label, c["max_overlap_error"]))
    check(c["max_normal_error"] < 1e-9 * (1 + fmax), "%s: force on i from j along j→i = normal_force (largest error %.3g N)" % (label, c["max_normal_error"]))
    check(c["max_split_error"] < 1e-6 * fmax + 1e-12, "%s: |force|² = normal² + tangential² (largest error %.3g N)" % (label, c["max_split_error"]))
    mu = scene_toml(d_)["material"][0].get("sliding_friction")
    if c["n_sliding_checked"]:
        lo, hi = c["sliding_ratio_range"]
        check(close(lo, mu, 1e-6) and close(hi, mu, 1e-6), "%s: %d sliding contacts at the Coulomb limit: F_t/F_n %.9g … %.9g = μ %s"
              % (label, c["n_sliding_checked"], lo, hi, mu))
    else:
        print("  note %s: no sliding contact in the checked steps" % label)
    bk = baked(d_)
    check(close(bk["CONTACT_FORCE_MAX"], max(0.0, c["normal_force_p99_median"]), 1e-12),
          "%s: view.py's tube scale is the median over frames of their normal forces' 99th percentile, %.6g N "
          "(ParaView: %.6g N; largest force %.6g N)"
          % (label, bk["CONTACT_FORCE_MAX"], c["normal_force_p99_median"], c["cell_array_ranges_all"]["normal_force"][1]))
    if key != "box":
        continue
    v = load(T + "/box_contacts.json")
    r0, r1 = bk["TUBE_RADIUS"]
    tr = (v.get("contacts") or {}).get("tube_radius_range")
    print("  box_contacts: %s" % v.get("contacts"))
    check(v["contacts_shown"] and v["contacts"]["n_lines"] == c["n_cells"][-1],
          "box_contacts: the force chains of the last frame drawn (%s tubes)" % v["contacts"]["n_lines"])
    check(tr is not None and r0 - 1e-9 <= tr[0] <= tr[1] <= r1 + 1e-9 and tr[1] > tr[0],
          "box_contacts: tube radii %s within %s .. %s m, growing with the normal force" % (tr, r0, r1))
    v0 = load(T + "/box_contacts_t0.json")
    check(v0["contacts"]["n_lines"] == c["n_cells"][0], "box_contacts_t0: %d contacts at t = 0" % v0["contacts"]["n_lines"])

print("== %d failure(s)" % len(failures))
sys.exit(1 if failures else 0)
EOF
"$PY" "$T/check.py" "$T" "$TUT" "$BOX" "${NO_GUI:-0}" || fail "see above"

# --- legacy .vtk precision ----------------------------------------------------------------------
# Issue 8: the legacy files declared float, so ParaView read positions 2e-9 m off. ParaView must
# read frame 1 (step 100) of the tutorial exactly as motion_data.txt has it at step 100.
LEGACY_PROBE="$(cd "$(dirname "$0")" && pwd)/probes/pv_legacy_precision.py"
pvbatch_x "$LEGACY_PROBE" "$TUT/output/ptcl_0001.vtk" >"$T/legacy.out" 2>"$T/legacy.err" ||
    { tail -n 10 "$T/legacy.err"; fail "pv_legacy_precision.py"; }
"$PY" - "$T/legacy.out" "$TUT/motion_data.txt" <<'EOF' || fail "legacy .vtk precision"
import json, sys
line = [l for l in open(sys.argv[1]) if l.startswith("PRECISION_JSON: ")][0]
got = json.loads(line[len("PRECISION_JSON: "):])
head, *rows = [l.strip().split(",") for l in open(sys.argv[2]) if l.strip()]
row = dict(zip(head, [r for r in rows if r[0] == "100"][0]))
want = [float(row[k]) for k in ("x", "y", "z")]
ok = got["data_type"] == "double" and got["first_point"] == want
print(("  ok   " if ok else "  FAIL ") + "legacy ptcl_0001.vtk in ParaView: %s %r, motion_data.txt %r"
      % (got["data_type"], got["first_point"], want))
sys.exit(0 if ok else 1)
EOF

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
    fail "ffprobe is not installed (apt-get install -y ffmpeg), or $VIDEO_CHECK is missing: the video cannot be checked"
fi

echo "PASS: ParaView check"
