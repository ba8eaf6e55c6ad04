#!/usr/bin/env bash
# Real-tool check of `grains export blender` with Blender (tested with Debian 12's Blender 3.4.1).
#
#   scripts/realtools/blender.sh [GRAINS_BIN]        (default target/release/grains)
#
# 1. runs the tutorial (examples/tutorial.toml) and exports it (320x180, Workbench);
# 2. imports DIR/blender/scene.glb with scripts/realtools/probes/blender_probe.py and checks the particle's
#    location at the first and last keyframe against the run's first and last frame positions
#    (from motion_data.txt, at the frame times of the run's series) after glTF -> Blender axes
#    (x, y, z) -> (x, -z, y), within 1e-6 m; the key count and the last key's frame (t * fps);
# 3. renders frames 1-2 with `blender -b -P DIR/blender/open.py -s 1 -e 2 -a`, checks the PNGs exist
#    at 320x180 and that the sphere is drawn where and as large as the glTF camera predicts.
# Optional: BIG_RUN=DIR (a run folder, e.g. the bench's GRAINS_BENCH_KEEP=DIR/shared) also exports DIR and
# times Blender's import of it. KEEP=1 keeps the temporary folder. Exit status: 0 pass, 1 fail, 2 no tools.
set -uo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${1:-target/release/grains}
case "$BIN" in /*) ;; *) BIN="$ROOT/$BIN" ;; esac
PROBES="$(cd "$(dirname "$0")" && pwd)/probes"
PY=/usr/bin/python3; [ -x "$PY" ] || PY=$(command -v python3)
[ -x "$BIN" ] || { echo "FAIL: no grains binary at $BIN (cargo build --release)"; exit 2; }
command -v blender >/dev/null || { echo "SKIP: blender not installed (apt-get install -y blender)"; exit 2; }
true

T=$(mktemp -d /tmp/grains-blender.XXXXXX)
if [ "${KEEP:-0}" = 1 ]; then echo "keeping $T"; else trap 'rm -rf "$T"' EXIT; fi
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
secs() { date +%s.%N; }
elapsed() { "$PY" -c "import sys; print('%.2f' % (float(sys.argv[2]) - float(sys.argv[1])))" "$1" "$(secs)"; }

echo "blender: $(blender -b --factory-startup --version 2>/dev/null | head -1)"
cd "$ROOT"

# 1. Run and export.
s=$(secs)
if ! "$BIN" run examples/tutorial.toml --out "$T/tut" >"$T/run.log" 2>&1; then
  cat "$T/run.log"; echo "FAIL: grains run"; exit 1
fi
echo "grains run examples/tutorial.toml: $(elapsed "$s") s"
s=$(secs)
if ! "$BIN" export blender "$T/tut" --engine workbench --width 320 --height 180 >"$T/export.log" 2>&1; then
  cat "$T/export.log"; echo "FAIL: grains export blender"; exit 1
fi
echo "grains export blender: $(elapsed "$s") s, scene.glb $(stat -c %s "$T/tut/blender/scene.glb") bytes"
[ -f "$T/tut/blender/open.py" ] || fail "no open.py"

# 2. Import with blender_probe.py and compare keyframes with the run.
s=$(secs)
blender -b --factory-startup -P "$PROBES/blender_probe.py" -- gltf "$T/tut/blender/scene.glb" \
  --object particle_0 --json "$T/check.json" >"$T/check.log" 2>&1
rc=$?
echo "blender glTF import (blender_probe.py): $(elapsed "$s") s, exit $rc"
[ $rc -eq 0 ] || { tail -20 "$T/check.log"; fail "blender_probe.py exited $rc"; }

"$PY" - "$T/tut" "$T/check.json" <<'EOF' || fails=$((fails + 1))
import csv, json, os, re, sys
run, check = sys.argv[1], sys.argv[2]
c = json.load(open(check))
# Frame times of the run: particles.pvd, else the legacy series.
pvd = os.path.join(run, "particles.pvd")
if os.path.isfile(pvd):
    times = [float(t) for t in re.findall(r'timestep="([^"]+)"', open(pvd).read())]
else:
    times = [f["time"] for f in json.load(open(os.path.join(run, "output", "ptcl.vtk.series")))["files"]]
rows = list(csv.DictReader(open(os.path.join(run, "motion_data.txt"))))
def pos_at(t):
    r = min(rows, key=lambda r: abs(float(r["time"]) - t))
    assert abs(float(r["time"]) - t) < 1e-9, "no motion_data row at t = %r" % t
    return [float(r["x"]), float(r["y"]), float(r["z"])]
fps = c["fps"]
ok = True
print("frames in the run: %d, t = %g .. %g s; Blender fps %g" % (len(times), times[0], times[-1], fps))
if c.get("object_n_keyframes") != len(times):
    print("FAIL: %s keyframes, the run has %d frames" % (c.get("object_n_keyframes"), len(times))); ok = False
for which, t in (("first", times[0]), ("last", times[-1])):
    x, y, z = pos_at(t)
    want = [x, -z, y]                      # glTF (x, y, z) -> Blender (x, -z, y)
    got = c[which]["location"]
    err = max(abs(a - b) for a, b in zip(got, want))
    fr = c[which]["frame"]
    print("%s key: frame %.4f (t*fps = %.4f), Blender location %s, expected %s, max error %.3g m"
          % (which, fr, t * fps, ["%.9f" % v for v in got], ["%.9f" % v for v in want], err))
    if err > 1e-6:
        print("FAIL: %s location off by %.3g m (> 1e-6)" % (which, err)); ok = False
    if abs(fr - t * fps) > 1e-3:
        print("FAIL: %s key at frame %g, expected %g" % (which, fr, t * fps)); ok = False
sc = c["first"]["scale"]
print("scale %s (radius 0.01 m)" % sc)
if max(abs(v - 0.01) for v in sc) > 1e-7:
    print("FAIL: scale is not the radius"); ok = False
sys.exit(0 if ok else 1)
EOF

# 3. Render two frames through open.py and look at them.
s=$(secs)
blender -b -P "$T/tut/blender/open.py" -s 1 -e 2 -a >"$T/render.log" 2>&1
rc=$?
echo "blender -b -P open.py -s 1 -e 2 -a: $(elapsed "$s") s, exit $rc"
grep '^open.py:' "$T/render.log" || true
[ $rc -eq 0 ] || { tail -20 "$T/render.log"; fail "render exited $rc"; }
for f in 0001 0002; do
  [ -s "$T/tut/blender/frames/$f.png" ] || fail "frames/$f.png not written"
done

# The sphere in frame 1 (t = 1/50 s): predicted from the glTF camera (read from scene.glb) and the
# particle position (motion_data.txt) by the pinhole projection; measured in the PNG by Blender.
cat >"$T/pixels.py" <<'EOF'
import csv, json, math, os, struct, sys
import bpy
argv = sys.argv[sys.argv.index("--") + 1:]
png, glb, motion, fps = argv[0], argv[1], argv[2], float(argv[3])
b = open(glb, "rb").read()
jlen = struct.unpack_from("<I", b, 12)[0]
g = json.loads(b[20:20 + jlen])
cam_node = next(n for n in g["nodes"] if "camera" in n)
cam = g["cameras"][cam_node["camera"]]["perspective"]
ex, ey, ez = cam_node["translation"]
t = 1.0 / fps
rows = list(csv.DictReader(open(motion)))
r = min(rows, key=lambda r: abs(float(r["time"]) - t))
px, py, pz, rad = float(r["x"]), float(r["y"]), float(r["z"]), float(r["radius"])
img = bpy.data.images.load(png)
W, H = img.size
pix = list(img.pixels[:])
# Sphere pixels: the checker's orange and cream stay warm when shaded (red above blue, cream by 8-10/255);
# the background and the walls are grey-blue (red 3-6/255 below blue).
xs, ys = [], []
for k in range(W * H):
    if pix[4 * k] - pix[4 * k + 2] > 3.5 / 255:
        xs.append(k % W); ys.append(k // W)   # Blender's rows run bottom-up
f = (H / 2) / math.tan(cam["yfov"] / 2)       # focal length, pixels
d = ez - pz
want_cx, want_cy = W / 2 + f * (px - ex) / d, H / 2 + f * (py - ey) / d
want_r = f * math.tan(math.asin(rad / d))     # apparent radius of a sphere on the axis
n = len(xs)
out = {"size": [W, H], "n_sphere_px": n, "want_area_px": math.pi * want_r ** 2, "want_centre": [want_cx, want_cy]}
if n:
    out["centre"] = [sum(xs) / n + 0.5, sum(ys) / n + 0.5]
print("PIXELS_JSON: " + json.dumps(out))
sys.stdout.flush()
os._exit(0)
EOF
if [ -s "$T/tut/blender/frames/0001.png" ]; then
  blender -b --factory-startup -P "$T/pixels.py" -- "$T/tut/blender/frames/0001.png" "$T/tut/blender/scene.glb" \
    "$T/tut/motion_data.txt" 50 >"$T/pixels.log" 2>&1
  "$PY" - "$T/pixels.log" <<'EOF' || fails=$((fails + 1))
import json, sys
line = [l for l in open(sys.argv[1]) if l.startswith("PIXELS_JSON: ")]
if not line:
    print("FAIL: pixel analysis did not run"); sys.exit(1)
p = json.loads(line[0].split(" ", 1)[1])
ok = p["size"] == [320, 180]
print("frame 1: %dx%d px; sphere %d px, predicted disc %.0f px; centre %s, predicted %s"
      % (p["size"][0], p["size"][1], p["n_sphere_px"], p["want_area_px"],
         ["%.1f" % v for v in p.get("centre", [])], ["%.1f" % v for v in p["want_centre"]]))
if not ok:
    print("FAIL: render size is not 320x180")
if not 0.85 * p["want_area_px"] <= p["n_sphere_px"] <= 1.15 * p["want_area_px"]:
    print("FAIL: sphere area off by more than 15 %"); ok = False
if "centre" not in p or max(abs(a - b) for a, b in zip(p["centre"], p["want_centre"])) > 2.0:
    print("FAIL: sphere centre more than 2 px from the prediction"); ok = False
sys.exit(0 if ok else 1)
EOF
fi

# Optional: a large run folder, to time the export and Blender's import.
if [ -n "${BIG_RUN:-}" ]; then
  s=$(secs)
  "$BIN" export blender "$BIG_RUN" >"$T/big_export.log" 2>&1 || fail "export of $BIG_RUN"
  echo "big run: export $(elapsed "$s") s: $(head -1 "$T/big_export.log")"
  s=$(secs)
  blender -b --factory-startup -P "$PROBES/blender_probe.py" -- gltf "$BIG_RUN/blender/scene.glb" \
    --object particle_0 >"$T/big_check.log" 2>&1 || fail "blender import of $BIG_RUN"
  echo "big run: blender import $(elapsed "$s") s"
fi

if [ $fails -eq 0 ]; then echo "PASS: blender checks"; exit 0; fi
echo "FAILED: $fails blender check(s)"; exit 1
