# blender -b --factory-startup -P blender_probe.py -- gltf FILE.glb --object NAME [--json OUT]
# Imports a glTF file into an empty scene and reports what a user then meets on object NAME: the scene's
# fps, the number of location keyframes, and its location (m, Blender axes) and scale at the first and
# last keyframe. Writes JSON to OUT (or prints it); exits 1 when the import or the object fails.
import json
import sys

import bpy

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if len(argv) < 2 or argv[0] != "gltf":
    print("usage: blender -b -P blender_probe.py -- gltf FILE.glb --object NAME [--json OUT]")
    sys.exit(2)
path = argv[1]
opt = {argv[k]: argv[k + 1] for k in range(2, len(argv) - 1, 2)}
name = opt.get("--object")

# Blender 3.4's glTF importer uses numpy's removed `bool` alias.
try:
    import numpy
    if not hasattr(numpy, "bool"):
        numpy.bool = bool
except ImportError:
    pass

bpy.ops.wm.read_factory_settings(use_empty=True)
try:
    bpy.ops.import_scene.gltf(filepath=path)
except Exception as e:  # noqa: BLE001 - report any importer failure
    print("import failed:", e)
    sys.exit(1)
scene = bpy.context.scene
obj = bpy.data.objects.get(name) if name else None
if obj is None:
    print("no object named %r; objects: %s" % (name, [o.name for o in bpy.data.objects][:10]))
    sys.exit(1)
fps = scene.render.fps / scene.render.fps_base
frames = []
action = obj.animation_data.action if obj.animation_data else None
if action is not None:
    for fc in action.fcurves:
        if fc.data_path == "location":
            frames = sorted({kp.co[0] for kp in fc.keyframe_points} | set(frames))


def state(frame):
    scene.frame_set(int(frame), subframe=frame - int(frame))
    return {"frame": frame, "location": list(obj.matrix_world.translation), "scale": list(obj.matrix_world.to_scale())}


out = {"fps": fps, "object": obj.name, "object_n_keyframes": len(frames),
       "n_objects": len(bpy.data.objects)}
if frames:
    out["first"] = state(frames[0])
    out["last"] = state(frames[-1])
text = json.dumps(out)
if "--json" in opt:
    with open(opt["--json"], "w") as f:
        f.write(text)
print(text)
