#!/usr/bin/env bash
# scripts/realtools/video.sh [BIN]
# Real-tool check of `grains render`: runs the tutorial case, renders it at 640x360 (small, for CI
# speed), and checks the MP4 with ffprobe (probes/video_probe.sh): codec h264, 50 fps,
# yuv420p, 640x360, and as many video frames as PNG frames rendered (= frames in the run).
# Then checks the GIF route that is taken when ffmpeg is not on PATH.
# BIN: the grains binary (default target/release/grains). Exit 0 = all checks passed.
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${1:-$root/target/release/grains}
CHECK="$(cd "$(dirname "$0")" && pwd)/probes/video_probe.sh"
PY=/usr/bin/python3; [ -x "$PY" ] || PY=$(command -v python3)

fail() { echo "FAIL: $*"; exit 1; }
[ -x "$BIN" ] || { echo "FAIL: no grains binary at $BIN (cargo build --release)"; exit 2; }
BIN=$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")
command -v ffmpeg >/dev/null || { echo "FAIL: ffmpeg is not installed (apt-get install -y ffmpeg)"; exit 2; }
[ -x "$CHECK" ] || { echo "FAIL: $CHECK not found (set VIDEO_CHECK)"; exit 2; }

T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
echo "== tutorial run"
"$BIN" run "$root/examples/tutorial.toml" --out "$T/tut" >"$T/run.log" 2>&1 || { cat "$T/run.log"; fail "grains run"; }
tail -n 1 "$T/run.log"
n_run=$(grep -c '<DataSet' "$T/tut/particles.pvd")
echo "frames in the run (particles.pvd): $n_run"

echo "== grains render (MP4 route)"
t0=$(date +%s.%N)
"$BIN" render "$T/tut" --size 640x360 >"$T/render.log" 2>&1 || { cat "$T/render.log"; fail "grains render"; }
t1=$(date +%s.%N)
cat "$T/render.log"
grep -q '^video: ffmpeg' "$T/render.log" || fail "render did not report the ffmpeg route"
n_png=$(ls "$T/tut/render"/frame_*.png | wc -l)
echo "PNG frames: $n_png; render wall time $(awk "BEGIN{printf \"%.1f\", $t1 - $t0}") s"
[ "$n_png" -eq "$n_run" ] || fail "rendered $n_png PNG frames, the run has $n_run"
mp4="$T/tut/render/movie.mp4"
ls "$T/tut/render" | grep -q '\.tmp$' && fail "a temporary file was left in $T/tut/render"
json=$("$CHECK" "$mp4") || { echo "$json"; fail "video_probe.sh rejected $mp4"; }
echo "$json" | "$PY" -c '
import json, sys
d = json.load(sys.stdin); n = int(sys.argv[1])
want = {"codec": "h264", "pix_fmt": "yuv420p", "width": 640, "height": 360, "frame_count": n}
bad = [f"{k} = {d.get(k)!r}, expected {v!r}" for k, v in want.items() if d.get(k) != v]
fps = d.get("fps")
if fps is None or abs(fps - 50.0) > 1e-6:
    bad.append(f"fps = {fps!r}, expected 50")
print("mp4: codec %s, %s, %sx%s, fps %s, frame_count %s (expected %d), duration %s s, %s bytes" % (
    d.get("codec"), d.get("pix_fmt"), d.get("width"), d.get("height"), d.get("fps"),
    d.get("frame_count"), n, d.get("duration"), d.get("size_bytes")))
for b in bad: print("  mismatch:", b)
sys.exit(1 if bad else 0)
' "$n_png" || fail "MP4 properties"

echo "== grains render without ffmpeg on PATH (GIF route)"
PATH=/nonexistent "$BIN" render "$T/tut" --size 160x90 --frames 0:40:2 --out "$T/gif" >"$T/gif.log" 2>&1 || { cat "$T/gif.log"; fail "render without ffmpeg"; }
cat "$T/gif.log"
grep -q 'GIF' "$T/gif.log" || fail "render did not report the GIF route"
[ -f "$T/gif/movie.gif" ] || fail "no $T/gif/movie.gif"
json=$("$CHECK" "$T/gif/movie.gif") || { echo "$json"; fail "video_probe.sh rejected the GIF"; }
echo "$json" | "$PY" -c '
import json, sys
d = json.load(sys.stdin)
print("gif: codec %s, %sx%s, frame_count %s (expected 21)" % (d.get("codec"), d.get("width"), d.get("height"), d.get("frame_count")))
sys.exit(0 if (d.get("codec"), d.get("width"), d.get("height"), d.get("frame_count")) == ("gif", 160, 90, 21) else 1)
' || fail "GIF properties"
echo "PASS: video.sh"
