# blender -b -P DIR/blender/open.py -P blender_scene.py [-- open.py options]
# Run after open.py in the same Blender: reports the scene that open.py made as JSON, to the file
# $PROBE_JSON (or stdout): the frame range, fps, render settings, the sun, and at each frame of
# $PROBE_FRAMES (comma-separated, default the first and last) the world matrix of every wall_*
# object and the evaluated colour and location of the first $PROBE_PARTICLES (default 50)
# particle_* objects. Environment variables, because open.py owns the arguments after `--`.
import json
import os
import sys

import bpy

scene = bpy.context.scene
r = scene.render
frames = os.environ.get("PROBE_FRAMES")
frames = [int(f) for f in frames.split(",")] if frames else [scene.frame_start, scene.frame_end]
n_part = int(os.environ.get("PROBE_PARTICLES", "50"))
parts = sorted((o for o in scene.objects if o.name.startswith("particle_")), key=lambda o: int(o.name.split("_")[1]))
walls = sorted((o for o in scene.objects if o.name.startswith("wall_")), key=lambda o: o.name)
suns = [o for o in scene.objects if o.type == "LIGHT"]
out = {
    "fps": r.fps / r.fps_base, "frame_start": scene.frame_start, "frame_end": scene.frame_end,
    "engine": r.engine, "resolution": [r.resolution_x, r.resolution_y], "file_format": r.image_settings.file_format,
    "ffmpeg": [r.ffmpeg.format, r.ffmpeg.codec], "filepath": r.filepath,
    "camera": scene.camera.name if scene.camera else None, "view_transform": scene.view_settings.view_transform,
    "n_particles": len(parts),
    "walls": {o.name: {"n_vertices": len(o.data.vertices), "n_faces": len(o.data.polygons),
                       "backface_culling": [s.material.use_backface_culling for s in o.material_slots if s.material]}
              for o in walls},
    "sun": [{"energy": s.data.energy, "angle": s.data.angle, "shadow_buffer_bias": s.data.shadow_buffer_bias,
             "direction": list(-s.matrix_world.to_3x3().col[2].normalized())} for s in suns],
    "workbench": {"light": scene.display.shading.light, "color_type": scene.display.shading.color_type,
                  "shadows": scene.display.shading.show_shadows,
                  "backface_culling": scene.display.shading.show_backface_culling},
    "frames": {},
}
for f in frames:
    scene.frame_set(f)
    fr = {"walls": {}, "particles": {}}
    for o in walls:
        m = o.matrix_world
        fr["walls"][o.name] = {"location": list(m.translation), "rotation": list(m.to_quaternion()),
                               "scale": list(m.to_scale())}
    for o in parts[:n_part]:
        fr["particles"][o.name] = {"color": list(o.color), "location": list(o.matrix_world.translation)}
    out["frames"][str(f)] = fr
text = json.dumps(out)
if os.environ.get("PROBE_JSON"):
    with open(os.environ["PROBE_JSON"], "w") as fh:
        fh.write(text)
else:
    print(text)
sys.stdout.flush()
