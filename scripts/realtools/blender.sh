#!/usr/bin/env bash
# Real-tool check of `grains export blender` with Blender (tested with Debian 12's Blender 3.4.1, CPU
# only) and ffprobe. About 1.5-3 minutes.
#
#   scripts/realtools/blender.sh [GRAINS_BIN]        (default target/release/grains)
#
# Tutorial (examples/tutorial.toml), exported with the defaults at 320x180:
#  1. import scene.glb (probes/blender_probe.py): the particle's location at the first and last key
#     against motion_data.txt after glTF -> Blender axes (x, y, z) -> (x, -z, y), within 1e-6 m; one
#     key per output frame, the last at frame (n - 1) (--speed auto); open.py's frame range has as
#     many frames as the run has output frames, at 50 fps (probes/blender_scene.py);
#  2. render frames 1-2 (Workbench, the default) and find the ball where the glTF camera's pinhole
#     projection puts it, and of that size;
#  3. render frame 1 with EEVEE (4 samples): the floor pixels in the ball's shadow (its core, from the
#     glb's sun and camera) are darker than the floor beside it by at least 0.3 in luminance (0..1);
#  4. --color-by speed: the colour keyed on the ball at frames 0, 100, 200, 299 is the Cool-to-Warm map
#     (Moreland's five control points, computed here) of |v| from the legacy output/ptcl_NNNN.vtk at
#     that frame, over 0 .. the largest |v| of all frames, within 0.01;
#  5. --texture a green PNG: the file is beside scene.glb and the rendered ball is green;
#  6. --every 10 --mp4: ffprobe finds an H.264 MP4 of 31 frames at 50 fps.
# Box (examples/box_settle.toml, 0.2 s), drum (examples/drum.toml, turning from t = 0 at 5 rad/s,
# 0.2 s) and hopper (examples/hopper.toml, plug removed at 0.05 s, 0.1 s), exported with the defaults:
#  7. every wall drawn (a mesh with faces), culled from behind; box: a Workbench render shows
#     coloured particles (the front walls do not hide them) and the colour bar's two end colours; drum: its wall at the last frame is
#     turned by 5 rad/s x 0.2 s about the axis; hopper: the orifice plate is there throughout and
#     the plug shrinks to nothing at 0.05 s. A Workbench frame of each is kept in $T/pictures.
# Optional: BIG_RUN=DIR (a run folder, e.g. the bench's GRAINS_BENCH_KEEP=DIR/shared) also exports DIR and
# times Blender's import of it. KEEP=1 keeps the temporary folder. Exit status: 0 pass, 1 fail, 2 no tools.
set -uo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${1:-target/release/grains}
case "$BIN" in /*) ;; *) BIN="$ROOT/$BIN" ;; esac
PROBES="$(cd "$(dirname "$0")" && pwd)/probes"
PY=/usr/bin/python3; [ -x "$PY" ] || PY=$(command -v python3)
[ -x "$BIN" ] || { echo "FAIL: no grains binary at $BIN (cargo build --release)"; exit 2; }
command -v blender >/dev/null || { echo "FAIL: blender is not installed (apt-get install -y blender)"; exit 2; }
# The checks need every tool: a missing one fails (issue 9: CI must not pass without them).
command -v ffprobe >/dev/null || { echo "FAIL: ffprobe is not installed (apt-get install -y ffmpeg)"; exit 2; }
HAVE_FFPROBE=1

T=$(mktemp -d /tmp/grains-blender.XXXXXX)
if [ "${KEEP:-0}" = 1 ]; then echo "keeping $T"; else trap 'rm -rf "$T"' EXIT; fi
mkdir -p "$T/pictures"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
secs() { date +%s.%N; }
elapsed() { "$PY" -c "import sys; print('%.1f' % (float(sys.argv[2]) - float(sys.argv[1])))" "$1" "$(secs)"; }
# pixels CHECK PNG GLB [ARGS]: run probes/blender_pixels.py and print its JSON.
pixels() {
  blender -b --factory-startup -P "$PROBES/blender_pixels.py" -- "$@" 2>&1 | sed -n 's/^PIXELS_JSON: //p'
}
# scene_probe DIR OUT.json FRAMES [open.py options]: open.py then probes/blender_scene.py.
scene_probe() {
  local dir=$1 json=$2 frames=$3; shift 3
  PROBE_JSON="$json" PROBE_FRAMES="$frames" blender -b -P "$dir/blender/open.py" -P "$PROBES/blender_scene.py" \
    -- "$@" >"$json.log" 2>&1 && [ -s "$json" ] || { tail -15 "$json.log"; fail "blender_scene.py on $dir"; }
}

echo "blender: $(blender -b --factory-startup --version 2>/dev/null | head -1)"
cd "$ROOT"
START=$(secs)

# Runs: the tutorial as it is; the box, drum and hopper shortened (fewer steps; the drum turns from
# t = 0 and faster, the hopper's plug goes at 0.05 s), so that their walls move within the run.
"$PY" - "$ROOT/examples" "$T" <<'EOF' || { echo "FAIL: writing the short scenes"; exit 1; }
import re, sys
ex, t = sys.argv[1], sys.argv[2]
def short(name, subs):
    s = open("%s/%s" % (ex, name)).read()
    for a, b in subs:
        s, n = re.subn(a, b, s, count=1, flags=re.M)
        assert n == 1, (name, a)
    open("%s/%s" % (t, name), "w").write(s)
short("box_settle.toml", [(r"^steps = .*$", "steps = 10000"), (r"^output_frequency = .*$", "output_frequency = 500")])
short("drum.toml", [(r"^steps = .*$", "steps = 5000"), (r"^output_frequency = .*$", "output_frequency = 250"),
                    (r"^start = 0\.3\b.*$", "start = 0.0"), (r"^angular_velocity = 1\.0\b.*$", "angular_velocity = 5.0")])
short("hopper.toml", [(r"^steps = .*$", "steps = 2500"), (r"^output_frequency = .*$", "output_frequency = 125"),
                      (r"^remove_at = 0\.4\b.*$", "remove_at = 0.05"),
                      (r'^file = "orifice_plate.stl"', 'file = "%s/orifice_plate.stl"' % ex)])
EOF
s=$(secs)
"$BIN" run examples/tutorial.toml --out "$T/tut" >"$T/run.log" 2>&1 || { cat "$T/run.log"; echo "FAIL: grains run"; exit 1; }
for n in box_settle drum hopper; do
  "$BIN" run "$T/$n.toml" --out "$T/$n" >"$T/run_$n.log" 2>&1 || { tail "$T/run_$n.log"; fail "grains run $n"; }
done
echo "grains run: tutorial, box, drum, hopper: $(elapsed "$s") s"
s=$(secs)
"$BIN" export blender "$T/tut" --width 320 --height 180 >"$T/export.log" 2>&1 || { cat "$T/export.log"; echo "FAIL: grains export blender"; exit 1; }
echo "grains export blender: $(elapsed "$s") s, scene.glb $(stat -c %s "$T/tut/blender/scene.glb") bytes"
[ -f "$T/tut/blender/open.py" ] || fail "no open.py"

# 1. Import with blender_probe.py and compare keyframes with the run.
s=$(secs)
blender -b --factory-startup -P "$PROBES/blender_probe.py" -- gltf "$T/tut/blender/scene.glb" \
  --object particle_0 --json "$T/check.json" >"$T/check.log" 2>&1
rc=$?
echo "blender glTF import (blender_probe.py): $(elapsed "$s") s, exit $rc"
[ $rc -eq 0 ] || { tail -20 "$T/check.log"; fail "blender_probe.py exited $rc"; }
# 2. Render two frames (Workbench, the default) with blender_scene.py's report, and find the ball.
s=$(secs)
PROBE_JSON="$T/tut_scene.json" PROBE_FRAMES=0 blender -b -P "$T/tut/blender/open.py" -P "$PROBES/blender_scene.py" \
  -s 1 -e 2 -a >"$T/render.log" 2>&1
rc=$?
echo "blender -b -P open.py -s 1 -e 2 -a (Workbench 320x180): $(elapsed "$s") s, exit $rc"
grep '^open.py:' "$T/render.log" || true
[ $rc -eq 0 ] && [ -s "$T/tut_scene.json" ] || { tail -20 "$T/render.log"; fail "render exited $rc"; }
"$PY" - "$T/tut" "$T/check.json" "$T/tut_scene.json" <<'EOF' || fails=$((fails + 1))
import csv, json, os, re, sys
run, check, sc = sys.argv[1], sys.argv[2], json.load(open(sys.argv[3]))
c = json.load(open(check))
times = [float(t) for t in re.findall(r'timestep="([^"]+)"', open(os.path.join(run, "particles.pvd")).read())]
rows = list(csv.DictReader(open(os.path.join(run, "motion_data.txt"))))
def pos_at(t):
    r = min(rows, key=lambda r: abs(float(r["time"]) - t))
    assert abs(float(r["time"]) - t) < 1e-9, "no motion_data row at t = %r" % t
    return [float(r["x"]), float(r["y"]), float(r["z"])]
ok = True
n = len(times)
print("frames in the run: %d, t = %g .. %g s; open.py: frames %d-%d at %g fps"
      % (n, times[0], times[-1], sc["frame_start"], sc["frame_end"], sc["fps"]))
if c.get("object_n_keyframes") != n:
    print("FAIL: %s keyframes, the run has %d frames" % (c.get("object_n_keyframes"), n)); ok = False
if sc["frame_end"] - sc["frame_start"] + 1 != n or sc["fps"] != 50:
    print("FAIL: open.py's animation is not the run's %d frames at 50 fps" % n); ok = False
for which, t, k in (("first", times[0], 0), ("last", times[-1], n - 1)):
    x, y, z = pos_at(t)
    want = [x, -z, y]                      # glTF (x, y, z) -> Blender (x, -z, y)
    got = c[which]["location"]
    err = max(abs(a - b) for a, b in zip(got, want))
    fr = c[which]["frame"]
    print("%s key: glTF time %.4f s (output frame %d), location error %.3g m" % (which, fr / c["fps"], k, err))
    if err > 1e-6:
        print("FAIL: %s location off by %.3g m (> 1e-6)" % (which, err)); ok = False
    # The probe imports at Blender's default fps: the key's glTF time is frame / fps, and
    # --speed auto puts output frame k at k / 50 s.
    if abs(fr / c["fps"] * 50 - k) > 1e-3:
        print("FAIL: %s key at glTF time %g s, expected %d / 50 (one Blender frame per output frame)"
              % (which, fr / c["fps"], k)); ok = False
if max(abs(v - 0.01) for v in c["first"]["scale"]) > 1e-7:
    print("FAIL: scale is not the radius"); ok = False
sys.exit(0 if ok else 1)
EOF

for f in 0001 0002; do
  [ -s "$T/tut/blender/frames/$f.png" ] || fail "frames/$f.png not written"
done
cp "$T/tut/blender/frames/0001.png" "$T/pictures/tutorial_workbench.png" 2>/dev/null
p=$(pixels sphere "$T/tut/blender/frames/0001.png" "$T/tut/blender/scene.glb" "$T/tut/motion_data.txt" 0.001)
"$PY" - "$p" <<'EOF' || fails=$((fails + 1))
import json, sys
if not sys.argv[1]:
    print("FAIL: pixel analysis did not run"); sys.exit(1)
p = json.loads(sys.argv[1])
ok = p["size"] == [320, 180]
print("frame 1: %dx%d px; ball %d px, predicted %d px; centre %s, predicted %s"
      % (p["size"][0], p["size"][1], p["n_sphere_px"], p["want_area_px"],
         ["%.1f" % v for v in p.get("centre", [])], ["%.1f" % v for v in p["want_centre"]]))
if not ok:
    print("FAIL: render size is not 320x180")
if not 0.85 * p["want_area_px"] <= p["n_sphere_px"] <= 1.15 * p["want_area_px"]:
    print("FAIL: ball area off by more than 15 %"); ok = False
if "centre" not in p or max(abs(a - b) for a, b in zip(p["centre"], p["want_centre"])) > 2.0:
    print("FAIL: ball centre more than 2 px from the prediction"); ok = False
sys.exit(0 if ok else 1)
EOF

# 3. EEVEE: the ball's shadow on the floor.
s=$(secs)
blender -b -P "$T/tut/blender/open.py" -s 1 -e 1 -a -- --engine EEVEE --samples 4 --out "$T/eevee/" >"$T/eevee.log" 2>&1
rc=$?
echo "EEVEE frame 1 (320x180, 4 samples): $(elapsed "$s") s, exit $rc"
[ $rc -eq 0 ] && [ -s "$T/eevee/0001.png" ] || { tail -20 "$T/eevee.log"; fail "EEVEE render"; }
cp "$T/eevee/0001.png" "$T/pictures/tutorial_eevee.png" 2>/dev/null
p=$(pixels shadow "$T/eevee/0001.png" "$T/tut/blender/scene.glb" "$T/tut/motion_data.txt" 0.001)
"$PY" - "$p" <<'EOF' || fails=$((fails + 1))
import json, sys
if not sys.argv[1]:
    print("FAIL: shadow analysis did not run"); sys.exit(1)
p = json.loads(sys.argv[1])
print("EEVEE shadow: %d floor px in the shadow's core, mean luminance %s; %d floor px beside it, %s"
      % (p["n_core_px"], p["core_lum"], p["n_beside_px"], p["beside_lum"]))
ok = p["n_core_px"] >= 10 and p["n_beside_px"] >= 10
if not ok:
    print("FAIL: too few floor pixels to compare")
elif not p["core_lum"] < p["beside_lum"] - 0.3:
    print("FAIL: no shadow: the floor under the ball is not darker than beside it by 0.3"); ok = False
sys.exit(0 if ok else 1)
EOF

# 4. --color-by speed: the keyed colours are the colour map of |v| over the whole run.
"$BIN" export blender "$T/tut" --width 320 --height 180 --color-by speed >"$T/export_speed.log" 2>&1 || fail "export --color-by speed"
scene_probe "$T/tut" "$T/tut_speed.json" 0,100,200,299
"$PY" - "$T/tut" "$T/tut_speed.json" <<'EOF' || fails=$((fails + 1))
import json, math, os, re, sys
run, sc = sys.argv[1], json.load(open(sys.argv[2]))
def speed(path):
    lines = open(path).read().split("\n")
    k = next(i for i, l in enumerate(lines) if l.startswith("VECTORS trans_velocity"))
    v = [float(x) for x in lines[k + 1].split()]
    return math.sqrt(sum(c * c for c in v))
series = json.load(open(os.path.join(run, "output", "ptcl.vtk.series")))["files"]
speeds = [speed(os.path.join(run, "output", f["name"])) for f in series]
times = [f["time"] for f in series]
lo, hi = 0.0, max(speeds)                # a magnitude's map starts at 0 (RunSurvey::color_range)
pts = [(0.0, (59, 76, 192)), (0.25, (141, 176, 254)), (0.5, (221, 221, 221)), (0.75, (244, 154, 123)), (1.0, (180, 4, 38))]
lin = lambda c: c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4
def cool_warm(s):
    s = min(max(s, 0.0), 1.0)
    for (a, ca), (b, cb) in zip(pts, pts[1:]):
        if s <= b:
            t = (s - a) / (b - a)
            return [lin(x / 255) + t * (lin(y / 255) - lin(x / 255)) for x, y in zip(ca, cb)]
ok = True
print("tutorial speed over %d frames: %.4f .. %.4f m/s" % (len(speeds), lo, hi))
# Blender frame k is output frame k, at t = k * 0.001 s (output every 100 steps of 1e-5 s).
for f in ("0", "100", "200", "299"):
    k = min(range(len(times)), key=lambda i: abs(times[i] - int(f) * 0.001))
    assert abs(times[k] - int(f) * 0.001) < 1e-9, "no legacy frame at t = %g" % (int(f) * 0.001)
    got = sc["frames"][f]["particles"]["particle_0"]["color"][:3]
    want = cool_warm((speeds[k] - lo) / (hi - lo))
    err = max(abs(a - b) for a, b in zip(got, want))
    print("frame %s: |v| = %.4f m/s, keyed colour %s, map %s, error %.2g"
          % (f, speeds[k], ["%.3f" % v for v in got], ["%.3f" % v for v in want], err))
    if err > 0.01:
        print("FAIL: keyed colour at frame %s is not the colour map of the speed" % f); ok = False
if sc["workbench"]["color_type"] != "OBJECT":
    print("FAIL: Workbench does not show the object colour"); ok = False
sys.exit(0 if ok else 1)
EOF

# 5. --texture: a green PNG (written here, 64x32) on the ball.
"$PY" - "$T/green.png" <<'EOF'
import struct, sys, zlib
w, h = 64, 32
rows = b"".join(b"\0" + b"".join(bytes((40, 200, 60) if (x // 8 + y // 8) % 2 else (20, 150, 40)) for x in range(w)) for y in range(h))
chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
open(sys.argv[1], "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                              + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))
EOF
"$BIN" export blender "$T/tut" --width 320 --height 180 --texture "$T/green.png" >"$T/export_tex.log" 2>&1 || fail "export --texture"
cmp -s "$T/green.png" "$T/tut/blender/texture.png" || fail "--texture: the PNG is not copied beside scene.glb"
blender -b -P "$T/tut/blender/open.py" -s 1 -e 1 -a -- --out "$T/tex/" >"$T/tex.log" 2>&1 || { tail "$T/tex.log"; fail "render with --texture"; }
p=$(pixels green "$T/tex/0001.png" "$T/tut/blender/scene.glb")
"$PY" - "$p" <<'EOF' || fails=$((fails + 1))
import json, sys
p = json.loads(sys.argv[1]) if sys.argv[1] else {}
print("--texture green.png: %s green px in frame 1" % p.get("green_px"))
sys.exit(0 if p.get("green_px", 0) > 500 else (print("FAIL: the ball is not green") or 1))
EOF

# 6. Straight to MP4: --every 10 keeps 31 of the 301 frames, one Blender frame each, at 50 fps.
s=$(secs)
"$BIN" export blender "$T/tut" --width 320 --height 180 --every 10 --mp4 "$T/tut.mp4" >"$T/mp4.log" 2>&1 || { tail "$T/mp4.log"; fail "export --mp4"; }
echo "grains export blender --every 10 --mp4 (Workbench 320x180, 31 frames): $(elapsed "$s") s"
if [ $HAVE_FFPROBE = 1 ] && [ -s "$T/tut.mp4" ]; then
  probe=$(ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=codec_name,r_frame_rate,nb_read_frames,width,height -of csv=p=0 "$T/tut.mp4")
  echo "ffprobe: $probe (codec, width, height, fps, frames)"
  [ "$probe" = "h264,320,180,50/1,31" ] || fail "MP4 is not H.264 320x180, 31 frames at 50 fps"
elif [ $HAVE_FFPROBE = 1 ]; then
  fail "no MP4 written"
fi

# 7. Walls of the box, the drum and the hopper.
for n in box_settle drum hopper; do
  "$BIN" export blender "$T/$n" --width 320 --height 180 >"$T/export_$n.log" 2>&1 || { tail "$T/export_$n.log"; fail "export $n"; continue; }
  s=$(secs)
  PROBE_JSON="$T/${n}_scene.json" PROBE_FRAMES=0,2,20 blender -b -P "$T/$n/blender/open.py" \
    -P "$PROBES/blender_scene.py" -s 20 -e 20 -a -- --out "$T/${n}_frames/" >"$T/render_$n.log" 2>&1 \
    && [ -s "$T/${n}_scene.json" ] || { tail -15 "$T/render_$n.log"; fail "render $n"; }
  echo "$n: open.py and a Workbench frame (320x180): $(elapsed "$s") s"
  cp "$T/${n}_frames/0020.png" "$T/pictures/$n.png" 2>/dev/null
done
p=$(pixels colours "$T/box_settle_frames/0020.png" "$T/box_settle/blender/scene.glb")
"$PY" - "$T" "$p" <<'EOF' || fails=$((fails + 1))
import json, math, os, sys
t, p = sys.argv[1], json.loads(sys.argv[2]) if sys.argv[2] else {}
ok = True
def load(n):
    return json.load(open(os.path.join(t, n + "_scene.json")))
for n, want in (("box_settle", 6), ("drum", 1), ("hopper", 7)):
    s = load(n)
    w = s["walls"]
    print("%s: %d walls drawn %s; %d particles; camera %s" % (n, len(w), sorted(w), s["n_particles"], s["camera"]))
    if len(w) != want or any(v["n_faces"] == 0 for v in w.values()):
        print("FAIL: %s: expected %d walls with faces" % (n, want)); ok = False
    if not s["workbench"]["backface_culling"] or not all(all(v["backface_culling"]) for v in w.values()):
        print("FAIL: %s: walls are not culled from behind" % n); ok = False
print("box, Workbench frame 20: %.1f %% of the picture (left of the colour bar) colour-map blue, %.1f %% red"
      % (100 * p.get("blue_fraction", 0), 100 * p.get("red_fraction", 0)))
if p.get("blue_fraction", 0) + p.get("red_fraction", 0) < 0.02:
    print("FAIL: box: the particles' colours do not show (front walls drawn over them?)"); ok = False
print("box: colour bar: %s blue px, %s red px" % (p.get("bar_low_px"), p.get("bar_high_px")))
if min(p.get("bar_low_px", 0), p.get("bar_high_px", 0)) < 20:
    print("FAIL: box: no colour bar in the render"); ok = False
# Drum: the wall turns about the drum's axis; the angle between its orientations at t = 0 and 0.2 s.
d = load("drum")["frames"]
q0, q1 = d["0"]["walls"]["wall_0"]["rotation"], d["20"]["walls"]["wall_0"]["rotation"]
dot = abs(sum(a * b for a, b in zip(q0, q1)))
angle = 2 * math.acos(min(1.0, dot))
print("drum: wall turned by %.4f rad from frame 0 to 20 (expected 5 rad/s x 0.2 s = 1.0 rad)" % angle)
if abs(angle - 1.0) > 0.01:
    print("FAIL: the drum does not turn as in the run"); ok = False
# Hopper: the plug (the disc, wall_5) is there at frame 2 (t = 0.01 s) and gone at frame 20 (0.1 s).
h = load("hopper")["frames"]
s2, s20 = h["2"]["walls"]["wall_5"]["scale"], h["20"]["walls"]["wall_5"]["scale"]
plate = load("hopper")["walls"]["wall_4"]
print("hopper: orifice plate %d vertices, %d faces; plug scale %s at 0.01 s, %s at 0.1 s"
      % (plate["n_vertices"], plate["n_faces"], ["%.2f" % v for v in s2], ["%.2f" % v for v in s20]))
if min(s2) < 0.99 or max(s20) > 1e-6:
    print("FAIL: the hopper's plug is not removed at 0.05 s"); ok = False
sys.exit(0 if ok else 1)
EOF
echo "pictures: $T/pictures (KEEP=1 keeps them)"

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

echo "total: $(elapsed "$START") s"
if [ $fails -eq 0 ]; then echo "PASS: blender checks"; exit 0; fi
echo "FAILED: $fails blender check(s)"; exit 1
