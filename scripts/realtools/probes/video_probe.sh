#!/usr/bin/env bash
# video_probe.sh FILE: what ffprobe sees in a video, as one JSON object (codec, pix_fmt, width, height,
# fps, frame_count (decoded frames), duration in s, size_bytes). Exit 1 if ffprobe cannot decode it.
set -euo pipefail
f=$1
out=$(ffprobe -v error -count_frames -select_streams v:0 \
  -show_entries stream=codec_name,pix_fmt,width,height,avg_frame_rate,r_frame_rate,nb_read_frames:format=duration,size \
  -of json "$f") || { echo '{"error": "ffprobe failed"}'; exit 1; }
python3 -c '
import json, sys
d = json.loads(sys.argv[1]); s = (d.get("streams") or [{}])[0]; fm = d.get("format") or {}
def rate(r):
    try:
        a, b = r.split("/"); return float(a) / float(b) if float(b) else None
    except Exception:
        return None
fps = rate(s.get("avg_frame_rate", "")) or rate(s.get("r_frame_rate", ""))
num = lambda v, t: t(v) if v not in (None, "N/A") else None
print(json.dumps({"codec": s.get("codec_name"), "pix_fmt": s.get("pix_fmt"), "width": s.get("width"),
    "height": s.get("height"), "fps": fps, "frame_count": num(s.get("nb_read_frames"), int),
    "duration": num(fm.get("duration"), float), "size_bytes": num(fm.get("size"), int)}))
' "$out"
